using System;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// The estimate in the shape of AR Foundation's ARLightEstimationData (same property names and
    /// types) and in AR Foundation's units, for code written against AR Foundation's light estimation.
    /// With AR Foundation installed, <c>EnvLightARFoundationExtensions.ToARLightEstimationData</c> returns the real struct.
    ///
    /// Units (ArLightEstimationMapping): brightness is a LINEAR Unity light intensity and lumens are
    /// brightness x 2000 (AR Foundation's UnitConversionUtility); mainLightColor (sRGB) and
    /// averageMainLightBrightness are the Light.color / Light.intensity that render the estimated main light in
    /// this project, what EnvLightManager writes to its driven Light, so AR Foundation's HDR sample
    /// (<c>light.color = mainLightColor; light.intensity = averageMainLightBrightness</c>) lights correctly;
    /// colorCorrection is sRGB; averageColorTemperature is derived from the ambient colour.
    /// </summary>
    public struct EnvLightLightEstimation
    {
        public SphericalHarmonicsL2? ambientSphericalHarmonics { get; set; }
        public float? averageBrightness { get; set; }
        public float? averageColorTemperature { get; set; }
        public float? averageIntensityInLumens { get; set; }
        public float? averageMainLightBrightness { get; set; }
        public Color? colorCorrection { get; set; }
        public Color? mainLightColor { get; set; }
        public Vector3? mainLightDirection { get; set; }
        public float? mainLightIntensityLumens { get; set; }

        // Beyond ARLightEstimationData (AR Foundation has no such fields; ToARLightEstimationData drops them):
        /// <summary>Fraction of the sphere the native world probe has seen (0..1); null with the world probe off.</summary>
        public float? worldProbeCoverage { get; set; }
        /// <summary>Frames fused into the native world probe since it last (re)started; null with the world probe off.</summary>
        public long? worldProbeFramesFused { get; set; }

        // Scratch for the conversions (per thread: From may be called from any thread), so an estimate allocates nothing.
        [ThreadStatic] static float[] t_Rgb, t_Encoded;

        /// <summary>The light encoding of the running project (colour space, GraphicsSettings.lightsUseLinearIntensity).</summary>
        public static LightIntensityMode ProjectMode()
        {
            return LightEncoding.ModeFor(QualitySettings.activeColorSpace == ColorSpace.Linear, GraphicsSettings.lightsUseLinearIntensity);
        }

        /// <summary>The estimate in AR Foundation's units for the running project.</summary>
        public static EnvLightLightEstimation From(EnvLightEstimate e) { return From(e, ProjectMode()); }

        /// <summary>The estimate in AR Foundation's units for the light encoding <paramref name="mode"/>.</summary>
        public static EnvLightLightEstimation From(EnvLightEstimate e, LightIntensityMode mode)
        {
            var d = new EnvLightLightEstimation
            {
                ambientSphericalHarmonics = e.ambientSphericalHarmonics,
                mainLightDirection = e.mainLightDirection,
                worldProbeCoverage = e.worldProbeCoverage,
                worldProbeFramesFused = e.worldProbeFramesFused,
            };
            if (t_Rgb == null) { t_Rgb = new float[3]; t_Encoded = new float[3]; }
            var rgb = t_Rgb; var encoded = t_Encoded;
            if (e.averageBrightness.HasValue)
            {
                d.averageBrightness = Math.Max(0f, e.averageBrightness.Value);
                d.averageIntensityInLumens = ArLightEstimationMapping.Lumens(e.averageBrightness.Value);
            }
            if (e.colorCorrection.HasValue)
            {
                var c = e.colorCorrection.Value;
                rgb[0] = c.r; rgb[1] = c.g; rgb[2] = c.b;
                ArLightEstimationMapping.ColorCorrection(rgb, encoded);
                d.colorCorrection = new Color(encoded[0], encoded[1], encoded[2], 1f);
            }
            if (e.ambientSphericalHarmonics.HasValue)
            {
                var sh = e.ambientSphericalHarmonics.Value;
                d.averageColorTemperature = ArLightEstimationMapping.ColorTemperatureKelvin(sh[0, 0], sh[1, 0], sh[2, 0]);
            }
            if (e.mainLightIntensity.HasValue)
            {
                var c = e.mainLightColor ?? new Color(1f, 1f, 1f, 1f);
                rgb[0] = c.r; rgb[1] = c.g; rgb[2] = c.b;
                float brightness;
                ArLightEstimationMapping.MainLight(rgb, e.mainLightIntensity.Value, mode, encoded, out brightness);
                d.mainLightColor = new Color(encoded[0], encoded[1], encoded[2], 1f);
                d.averageMainLightBrightness = brightness;
                d.mainLightIntensityLumens = ArLightEstimationMapping.Lumens(brightness);
            }
            return d;
        }
    }
}
