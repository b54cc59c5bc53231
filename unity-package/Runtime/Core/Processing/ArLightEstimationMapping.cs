// The numbers behind the ARLightEstimationData-shaped adapter (EnvLightLightEstimation), in pure
// C# so they are unit-tested. AR Foundation's fields come from ARCore / ARKit in their own units;
// EnvLight's estimate is relative radiance (1 = the radiance the frame shows as white). Each
// mapping below picks the AR Foundation unit where a conversion is meaningful and says what it is:
//
// * averageBrightness: ARCore's is the mean pixel intensity in gamma space (0..1). Here: the sRGB
//   encoding of the ambient's mean linear luminance, on the same 0..1 "frame white" scale.
// * averageIntensityInLumens / mainLightIntensityLumens: ARKit's lumens, where about 1000 is
//   "neutral" and apps set Light.intensity = lumens / 1000. Here: 1000 x the Unity light intensity
//   that reproduces the estimate (mean luminance for the ambient, irradiance / pi for the main
//   light), so that same division gives the right Light.intensity. NOT photometric lumens.
// * averageColorTemperature: kelvin from the ambient's mean chromaticity (McCamy's cubic on the
//   CIE 1931 xy of the linear Rec.709 colour). The camera's auto white balance shifts it toward
//   6500 K; values outside 1000..40000 K are clamped.
// * colorCorrection: rgb of the ambient mean colour divided by its luminance (linear), a = 1.
using System;

namespace EnvLight
{
    public static class ArLightEstimationMapping
    {
        public const float LumensPerUnityIntensity = 1000f;

        public static float Luminance(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

        /// <summary>The gamma-space (sRGB-encoded) brightness of a linear luminance, 0..1 for in-range values.</summary>
        public static float GammaBrightness(float linearLuminance) { return LightEncoding.LinearToSrgb(Math.Max(0f, linearLuminance)); }

        public static float Lumens(float unityIntensity) { return Math.Max(0f, unityIntensity) * LumensPerUnityIntensity; }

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
