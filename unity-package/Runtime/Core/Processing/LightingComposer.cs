// Turns a smoothed estimate into what the Unity layer applies: the ambient SH (scaled and blended
// toward the authored probe), the main light in Unity's units, average brightness and colour
// correction. Pure C#, unit-tested under mono; EnvLightManager only copies the results into
// UnityEngine types.
using System;

namespace EnvLight
{
    public sealed class ComposedLighting
    {
        /// <summary>Unity-form SH for RenderSettings.ambientProbe.</summary>
        public readonly float[] AmbientUnitySh = new float[27];
        public bool HasMainLight;
        /// <summary>Unit direction the main light travels (from the light into the scene): Quaternion.LookRotation(this).</summary>
        public readonly float[] MainLightTravelDirection = new float[3];
        /// <summary>Linear colour, max component 1. NOT what Light.color takes (sRGB): see <see cref="LightingComposer.UnityMainLight"/>.</summary>
        public readonly float[] MainLightColor = new float[3];
        /// <summary>Linear intensity in Unity's light units: irradiance / pi (Unity folds pi into light intensities) times the multiplier.</summary>
        public float MainLightIntensity;
        /// <summary>Linear Rec.709 luminance of the ambient's mean radiance (band-0 term).</summary>
        public float AverageBrightness;
        public bool HasColorCorrection;
        /// <summary>Ambient mean colour divided by its luminance.</summary>
        public readonly float[] ColorCorrection = new float[3];
    }

    public static class LightingComposer
    {
        /// <summary>Layout of the vector EnvLightManager smooths: 27 Unity-form SH, light colour (3), direction toward the light (3).</summary>
        public const int VectorLength = 33, ColorOffset = 27, DirectionOffset = 30;

        /// <param name="smoothed">[0..27) Unity-form world SH, [27..30) light colour (irradiance at normal incidence), [30..33) unit vector toward the light.</param>
        /// <param name="authoredUnitySh">The scene's authored ambient probe (Unity form), or null.</param>
        /// <param name="authoredBlend">0 = estimate, 1 = authored (for the SH; the manager blends the Light itself).</param>
        public static ComposedLighting Compose(float[] smoothed, float intensityMultiplier, float[] authoredUnitySh, float authoredBlend)
        {
            var c = new ComposedLighting();
            ComposeInto(smoothed, intensityMultiplier, authoredUnitySh, authoredBlend, c);
            return c;
        }

        /// <summary>As <see cref="Compose"/>, overwriting <paramref name="c"/> (no allocation: the manager reuses one instance).</summary>
        public static void ComposeInto(float[] smoothed, float intensityMultiplier, float[] authoredUnitySh, float authoredBlend, ComposedLighting c)
        {
            if (smoothed == null || smoothed.Length < VectorLength) throw new ArgumentException("smoothed must hold 33 floats", "smoothed");
            if (c == null) throw new ArgumentNullException("c");
            c.HasMainLight = false; c.HasColorCorrection = false; c.MainLightIntensity = 0f; c.AverageBrightness = 0f;
            float k = Math.Max(0f, intensityMultiplier);
            for (int i = 0; i < 27; i++) c.AmbientUnitySh[i] = smoothed[i] * k;
            float blend = Math.Min(1f, Math.Max(0f, authoredBlend));
            if (blend > 0f && authoredUnitySh != null) ShPacking.Lerp(c.AmbientUnitySh, authoredUnitySh, blend, c.AmbientUnitySh);

            float r = c.AmbientUnitySh[0], g = c.AmbientUnitySh[9], b = c.AmbientUnitySh[18];
            float lum = 0.2126f * r + 0.7152f * g + 0.0722f * b;
            c.AverageBrightness = Math.Max(0f, lum);
            if (lum > 1e-6f)
            {
                c.HasColorCorrection = true;
                c.ColorCorrection[0] = r / lum; c.ColorCorrection[1] = g / lum; c.ColorCorrection[2] = b / lum;
            }

            double dx = smoothed[DirectionOffset], dy = smoothed[DirectionOffset + 1], dz = smoothed[DirectionOffset + 2];
            double n = Math.Sqrt(dx * dx + dy * dy + dz * dz);
            float lr = smoothed[ColorOffset] * k / (float)Math.PI, lg = smoothed[ColorOffset + 1] * k / (float)Math.PI, lb = smoothed[ColorOffset + 2] * k / (float)Math.PI;
            float peak = Math.Max(lr, Math.Max(lg, lb));
            if (n > 1e-4 && peak > 0f && !float.IsInfinity(peak))
            {
                c.HasMainLight = true;
                c.MainLightTravelDirection[0] = (float)(-dx / n); c.MainLightTravelDirection[1] = (float)(-dy / n); c.MainLightTravelDirection[2] = (float)(-dz / n);
                c.MainLightColor[0] = Math.Max(0f, lr / peak); c.MainLightColor[1] = Math.Max(0f, lg / peak); c.MainLightColor[2] = Math.Max(0f, lb / peak);
                c.MainLightIntensity = peak;
            }
        }

        /// <summary>
        /// The Light.color / Light.intensity to write: the composed main light (linear colour, max 1, and
        /// Unity intensity) blended toward the authored Light by <paramref name="authoredBlend"/> in LINEAR
        /// terms, then encoded for Unity's light colour space (<see cref="LightEncoding"/>).
        /// <paramref name="authoredColor"/> is the authored Light.color as Unity stores it (sRGB).
        /// </summary>
        public static void UnityMainLight(ComposedLighting c, float[] authoredColor, float authoredIntensity, float authoredBlend,
            LightIntensityMode mode, float[] scratchLinear, float[] colorOut, out float intensityOut)
        {
            float blend = Math.Min(1f, Math.Max(0f, authoredBlend));
            for (int i = 0; i < 3; i++) scratchLinear[i] = c.MainLightColor[i] * c.MainLightIntensity;
            if (blend > 0f && authoredColor != null)
            {
                var a0 = scratchLinear[0]; var a1 = scratchLinear[1]; var a2 = scratchLinear[2];
                LightEncoding.Decode(authoredColor, authoredIntensity, mode, scratchLinear);
                scratchLinear[0] = a0 + (scratchLinear[0] - a0) * blend;
                scratchLinear[1] = a1 + (scratchLinear[1] - a1) * blend;
                scratchLinear[2] = a2 + (scratchLinear[2] - a2) * blend;
            }
            LightEncoding.Encode(scratchLinear, 1f, mode, colorOut, out intensityOut);
        }
    
        /// <summary>
        /// The SH a per-renderer probe target gets: the crop's ambient-only SH when the manager drives a
        /// main Light (that Light already lights the renderer; the full SH would count the dominant light
        /// twice), else the full SH; scaled by the multiplier and blended toward the authored probe.
        /// </summary>
        public static void TargetSh(EstimationOutput o, bool mainLightDriven, float intensityMultiplier, float[] authoredUnitySh, float authoredBlend, float[] into)
        {
            if (o == null) throw new ArgumentNullException("o");
            ShPacking.CheckLength(into);
            Array.Copy(mainLightDriven ? o.UnityAmbientWorld : o.UnityShWorld, into, 27);
            ShPacking.Scale(into, Math.Max(0f, intensityMultiplier));
            float blend = Math.Min(1f, Math.Max(0f, authoredBlend));
            if (blend > 0f && authoredUnitySh != null) ShPacking.Lerp(into, authoredUnitySh, blend, into);
        }
    }
}
