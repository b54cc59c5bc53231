using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// The estimate in the shape of AR Foundation's ARLightEstimationData (same property names and
    /// types), for code written against AR Foundation's light estimation. With AR Foundation installed,
    /// <c>EnvLightARFoundationExtensions.ToARLightEstimationData</c> returns the real struct.
    ///
    /// Units differ from ARCore/ARKit (see ArLightEstimationMapping and the package docs):
    /// averageBrightness is the sRGB-encoded mean luminance on EnvLight's "frame white = 1" scale;
    /// the *Lumens fields are 1000 x the Unity light intensity (so lumens / 1000, as AR Foundation's
    /// samples do, gives Light.intensity), not photometric lumens; averageColorTemperature is derived
    /// from the ambient colour; mainLightColor is LINEAR with intensity NOT folded in (ARCore folds it in).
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

        public static EnvLightLightEstimation From(EnvLightEstimate e)
        {
            var d = new EnvLightLightEstimation
            {
                ambientSphericalHarmonics = e.ambientSphericalHarmonics,
                colorCorrection = e.colorCorrection,
                mainLightDirection = e.mainLightDirection,
                mainLightColor = e.mainLightColor,
                worldProbeCoverage = e.worldProbeCoverage,
                worldProbeFramesFused = e.worldProbeFramesFused,
            };
            if (e.averageBrightness.HasValue)
            {
                d.averageBrightness = ArLightEstimationMapping.GammaBrightness(e.averageBrightness.Value);
                d.averageIntensityInLumens = ArLightEstimationMapping.Lumens(e.averageBrightness.Value);
            }
            if (e.ambientSphericalHarmonics.HasValue)
            {
                var sh = e.ambientSphericalHarmonics.Value;
                d.averageColorTemperature = ArLightEstimationMapping.ColorTemperatureKelvin(sh[0, 0], sh[1, 0], sh[2, 0]);
            }
            if (e.mainLightIntensity.HasValue)
            {
                d.mainLightIntensityLumens = ArLightEstimationMapping.Lumens(e.mainLightIntensity.Value);
                var c = e.mainLightColor ?? new Color(1f, 1f, 1f, 1f);
                d.averageMainLightBrightness = ArLightEstimationMapping.GammaBrightness(e.mainLightIntensity.Value * ArLightEstimationMapping.Luminance(c.r, c.g, c.b));
            }
            return d;
        }
    }
}
