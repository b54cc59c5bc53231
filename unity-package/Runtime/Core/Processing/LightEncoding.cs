// What to write into Unity's Light.color / Light.intensity so that the light Unity renders has a
// given LINEAR colour and intensity. Unity treats Light.color as an sRGB (gamma-encoded) colour:
//
//   Linear colour space, GraphicsSettings.lightsUseLinearIntensity = true (URP, HDRP):
//       rendered = GammaToLinear(color) * intensity
//   Linear colour space, lightsUseLinearIntensity = false (the Built-in RP default):
//       rendered = GammaToLinear(color * intensity)            (intensity applied in gamma space)
//   Gamma colour space: shading happens on gamma values, so the light must carry
//       color * intensity = LinearToGamma(wanted)               (same numbers as the case above)
//
// The estimate is linear (radiance relative to the frame's white), so writing it straight into
// Light.color would make coloured lights too saturated and dim lights too dark. Pure C#; the sRGB
// curve is IEC 61966-2-1, the one Unity's Mathf.GammaToLinearSpace / Color.linear use.
using System;

namespace EnvLight
{
    public enum LightIntensityMode
    {
        /// <summary>Linear colour space with GraphicsSettings.lightsUseLinearIntensity = true (URP/HDRP always).</summary>
        LinearColorLinearIntensity,
        /// <summary>Linear colour space with lightsUseLinearIntensity = false (Built-in RP default).</summary>
        LinearColorGammaIntensity,
        /// <summary>Gamma colour space.</summary>
        GammaColorSpace,
    }

    public static class LightEncoding
    {
        public static LightIntensityMode ModeFor(bool linearColorSpace, bool lightsUseLinearIntensity)
        {
            if (!linearColorSpace) return LightIntensityMode.GammaColorSpace;
            return lightsUseLinearIntensity ? LightIntensityMode.LinearColorLinearIntensity : LightIntensityMode.LinearColorGammaIntensity;
        }

        public static float SrgbToLinear(float v)
        {
            if (v <= 0f) return 0f;
            if (v <= 0.04045f) return v / 12.92f;
            return (float)Math.Pow((v + 0.055) / 1.055, 2.4);
        }

        public static float LinearToSrgb(float v)
        {
            if (v <= 0f) return 0f;
            if (v <= 0.0031308f) return v * 12.92f;
            return (float)(1.055 * Math.Pow(v, 1.0 / 2.4) - 0.055);
        }

        /// <summary>
        /// Light.color (rgb, max component 1) and Light.intensity that make Unity render the linear
        /// colour <paramref name="linearRgb"/> (any scale) times <paramref name="linearIntensity"/>.
        /// </summary>
        public static void Encode(float[] linearRgb, float linearIntensity, LightIntensityMode mode, float[] colorOut, out float intensityOut)
        {
            if (linearRgb == null || linearRgb.Length < 3) throw new ArgumentException("linearRgb needs 3 floats", "linearRgb");
            if (colorOut == null || colorOut.Length < 3) throw new ArgumentException("colorOut needs 3 floats", "colorOut");
            float k = Math.Max(0f, linearIntensity);
            if (mode == LightIntensityMode.LinearColorLinearIntensity)
            {
                float peak = Math.Max(linearRgb[0], Math.Max(linearRgb[1], linearRgb[2]));
                if (!(peak > 0f) || !(k > 0f)) { Clear(colorOut); intensityOut = 0f; return; }
                for (int c = 0; c < 3; c++) colorOut[c] = LinearToSrgb(Math.Max(0f, linearRgb[c]) / peak);
                intensityOut = peak * k;
                return;
            }
            // Gamma-space intensity: the product color * intensity is gamma-encoded as a whole.
            float g0 = LinearToSrgb(Math.Max(0f, linearRgb[0]) * k), g1 = LinearToSrgb(Math.Max(0f, linearRgb[1]) * k), g2 = LinearToSrgb(Math.Max(0f, linearRgb[2]) * k);
            float gpeak = Math.Max(g0, Math.Max(g1, g2));
            if (!(gpeak > 0f)) { Clear(colorOut); intensityOut = 0f; return; }
            colorOut[0] = g0 / gpeak; colorOut[1] = g1 / gpeak; colorOut[2] = g2 / gpeak;
            intensityOut = gpeak;
        }

        /// <summary>The linear colour (times intensity) Unity renders for a Light.color/intensity pair: the inverse of <see cref="Encode"/>.</summary>
        public static void Decode(float[] color, float intensity, LightIntensityMode mode, float[] linearOut)
        {
            if (color == null || color.Length < 3) throw new ArgumentException("color needs 3 floats", "color");
            if (linearOut == null || linearOut.Length < 3) throw new ArgumentException("linearOut needs 3 floats", "linearOut");
            float k = Math.Max(0f, intensity);
            for (int c = 0; c < 3; c++)
                linearOut[c] = mode == LightIntensityMode.LinearColorLinearIntensity
                    ? SrgbToLinear(Math.Max(0f, color[c])) * k
                    : SrgbToLinear(Math.Max(0f, color[c]) * k);
        }

        static void Clear(float[] c) { c[0] = 0f; c[1] = 0f; c[2] = 0f; }
    }
}
