// The numbers behind the ARLightEstimationData-shaped values (EnvLightLightEstimation and the AR
// Foundation adapter), in pure C# so they are unit-tested. They follow AR Foundation's own units,
// so that code written for AR Foundation's light estimation lights a scene correctly with them:
//
// * Brightness is a Unity light intensity, LINEAR (not gamma-encoded), and lumens are brightness x
//   2000: AR Foundation's UnitConversionUtility (k_MaxLuminosity = 2000; ConvertBrightnessToLumens
//   = brightness x 2000 clamped to 0..2000, ConvertLumensToBrightness = lumens / 2000 clamped to 0..1)
//   and its simulation, which reports a Light's intensity as its brightness. Both fields are set, so
//   AR Foundation's getters return them as they are (its clamps apply only when it converts one into
//   the other); a brightness above 1 is kept.
// * mainLightColor / averageMainLightBrightness are exactly the Light.color (sRGB, max component 1)
//   and Light.intensity that make Unity render the estimated linear light in this project
//   (LightEncoding: colour space and GraphicsSettings.lightsUseLinearIntensity), i.e. what
//   EnvLightManager writes to its own driven Light. AR Foundation's HDR light estimation sample does
//   light.color = mainLightColor; light.intensity = averageMainLightBrightness.
// * averageBrightness: the ambient's mean linear luminance (SH band 0, the "frame white = 1" scale)
//   as a Unity intensity; averageIntensityInLumens = 2000 x that.
// * colorCorrection: the ambient's mean colour over its luminance, sRGB-encoded as Light.color and
//   ARCore's colour correction are (so light.color = colorCorrection tints correctly), a = 1.
// * averageColorTemperature: kelvin from the ambient's mean chromaticity (McCamy's cubic on the
//   CIE 1931 xy of the linear Rec.709 colour). The camera's auto white balance shifts it toward
//   6500 K; values outside 1000..40000 K are clamped.
using System;

namespace EnvLight
{
    public static class ArLightEstimationMapping
    {
        /// <summary>AR Foundation's UnitConversionUtility.k_MaxLuminosity: lumens per unit of brightness.</summary>
        public const float LumensPerBrightness = 2000f;

        public static float Luminance(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

        /// <summary>Lumens for a (linear) brightness, as AR Foundation converts: brightness x 2000 (not clamped: see the file comment).</summary>
        public static float Lumens(float brightness) { return Math.Max(0f, brightness) * LumensPerBrightness; }

        /// <summary>
        /// The Light.color (sRGB, max 1) and Light.intensity that render the linear main light
        /// <paramref name="linearColor"/> (max component 1) x <paramref name="linearIntensity"/> in <paramref name="mode"/>:
        /// mainLightColor and averageMainLightBrightness.
        /// </summary>
        public static void MainLight(float[] linearColor, float linearIntensity, LightIntensityMode mode, float[] colorOut, out float brightnessOut)
        {
            LightEncoding.Encode(linearColor, linearIntensity, mode, colorOut, out brightnessOut);
        }

        /// <summary>The ambient colour ratio (linear, luminance 1) as an sRGB colour for Light.color.</summary>
        public static void ColorCorrection(float[] linearRatio, float[] srgbOut)
        {
            for (int c = 0; c < 3; c++) srgbOut[c] = LightEncoding.LinearToSrgb(Math.Max(0f, linearRatio[c]));
        }

        /// <summary>Correlated colour temperature (K) of a linear Rec.709 colour, or null for black / non-finite input.</summary>
        public static float? ColorTemperatureKelvin(float r, float g, float b)
        {
            if (!(r >= 0f && g >= 0f && b >= 0f) || float.IsInfinity(r + g + b)) return null;
            // linear Rec.709 / sRGB primaries, D65 -> CIE XYZ
            double X = 0.4124 * r + 0.3576 * g + 0.1805 * b;
            double Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
            double Z = 0.0193 * r + 0.1192 * g + 0.9505 * b;
            double s = X + Y + Z;
            if (!(s > 1e-9)) return null;
            double x = X / s, y = Y / s;
            double n = (x - 0.3320) / (0.1858 - y);          // McCamy 1992
            double cct = 449.0 * n * n * n + 3525.0 * n * n + 6823.3 * n + 5520.33;
            return (float)Math.Min(40000.0, Math.Max(1000.0, cct));
        }
    }
}
