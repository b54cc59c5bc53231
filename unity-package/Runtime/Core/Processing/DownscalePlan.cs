// How a camera frame is shrunk on the GPU before readback. Pure C# (tested under mono); the Unity
// side (GpuFrameDownscaler) only executes the plan with Graphics.Blit.
//
// * Aspect: the readback keeps the source region's aspect ratio (the long side is MaxSide). A
//   fixed 4:3 target would stretch a 16:9 camera image, and the classical estimator derives the
//   vertical field of view from the frame's aspect, so a stretch also bends every direction.
// * Anti-aliasing: one bilinear blit from 1280 to 256 pixels samples only 4 of every 25 source
//   pixels, so a lamp a few pixels wide appears or vanishes as the head moves and the main light
//   flickers. The plan first resizes by less than 2x to target x 2^k, then halves exactly per pass
//   (a bilinear tap exactly between four texels is a 2x2 box filter): a box pyramid.
// * Linear light: averaging sRGB-encoded bytes darkens what is small and bright (a 3x3-pixel lamp
//   keeps about a fifth of its energy through a 5x reduction). Every average must be taken on
//   linear values, in both colour spaces. Unity's sampler decodes only sRGB-format textures and
//   only in the Linear colour space; a WebCamTexture or a UNorm render texture holding camera
//   bytes, and every texture in a Gamma-space project, is sampled as the encoded bytes. So the
//   first pass (EnvLightLinearDownsample.shader, pass 0) decodes each source texel itself when the
//   sampler did not (DecodeInShader) and averages its exact footprint; the pyramid runs on
//   half-float (linear) targets; the last pass (pass 1) encodes to sRGB into an 8-bit target whose
//   bytes are read back. Without that shader the frame is read back at full size instead
//   (FallbackSize) and the native library box-filters it in linear light.
using System;

namespace EnvLight
{
    public struct BlitSize
    {
        public int Width, Height;
        public BlitSize(int w, int h) { Width = w; Height = h; }
        public override string ToString() { return Width + "x" + Height; }
    }

    public static class DownscalePlan
    {
        /// <summary>Frames smaller than this on a side are rejected by the native library.</summary>
        public const int MinSide = 16;
        /// <summary>At most this many passes (a 16384-pixel source needs 7 halvings to 128).</summary>
        public const int MaxPasses = 12;

        /// <summary>
        /// The readback size for a source region of <paramref name="regionWidth"/> x <paramref name="regionHeight"/>
        /// pixels: the same aspect, the long side <paramref name="maxSide"/> (never upscaled), each side at least 16.
        /// </summary>
        public static BlitSize ReadbackSize(float regionWidth, float regionHeight, int maxSide)
        {
            if (!(regionWidth > 0f) || !(regionHeight > 0f)) throw new ArgumentException("region must have a positive size");
            maxSide = Math.Max(MinSide, maxSide);
            float longSide = Math.Max(regionWidth, regionHeight);
            float s = Math.Min(1f, maxSide / longSide);
            int w = Math.Max(MinSide, (int)Math.Round(regionWidth * s));
            int h = Math.Max(MinSide, (int)Math.Round(regionHeight * s));
            return new BlitSize(w, h);
        }

        /// <summary>
        /// Intermediate and final blit sizes from a source region to <paramref name="target"/>. The first pass
        /// resizes to target x 2^k (a ratio in [1, 2) per axis, so bilinear taps cover every source texel);
        /// every later pass halves exactly, which makes a bilinear tap a 2x2 box filter: a box pyramid.
        /// The last entry is the target.
        /// </summary>
        public static BlitSize[] Chain(float regionWidth, float regionHeight, BlitSize target)
        {
            var buffer = new BlitSize[MaxPasses];
            int n = ChainInto(regionWidth, regionHeight, target, buffer);
            var chain = new BlitSize[n];
            Array.Copy(buffer, chain, n);
            return chain;
        }

        /// <summary>As <see cref="Chain"/>, into a caller-owned buffer of at least <see cref="MaxPasses"/> entries; returns the pass count.</summary>
        public static int ChainInto(float regionWidth, float regionHeight, BlitSize target, BlitSize[] buffer)
        {
            if (target.Width <= 0 || target.Height <= 0) throw new ArgumentException("target must have a positive size");
            if (buffer == null || buffer.Length < MaxPasses) throw new ArgumentException("buffer needs MaxPasses entries", "buffer");
            int kx = Octaves(regionWidth / target.Width), ky = Octaves(regionHeight / target.Height);
            int halvings = Math.Min(MaxPasses - 1, Math.Max(kx, ky));
            for (int i = 0; i <= halvings; i++)
            {
                int j = halvings - i;                         // octaves above the target after pass i
                buffer[i] = new BlitSize(target.Width << Math.Min(j, kx), target.Height << Math.Min(j, ky));
            }
            return halvings + 1;
        }

        /// <summary>floor(log2(ratio)) for ratio >= 1, else 0 (never upscale in octaves).</summary>
        static int Octaves(float ratio)
        {
            int k = 0;
            while (k < MaxPasses - 1 && ratio >= 2f * (1 << k)) k++;
            return k;
        }

        /// <summary>
        /// Whether the intermediate/readback targets must be sRGB render textures so that the bytes read back
        /// are sRGB-encoded: yes when sampling the source decodes it (an sRGB texture) or when the source holds
        /// linear floating-point data (HDR), which must be encoded; no for 8-bit linear-format sources, whose
        /// bytes are copied as they are (they already hold the camera's sRGB values).
        /// </summary>
        public static bool TargetIsSrgb(bool sourceIsSrgbFormat, bool sourceIsFloatFormat)
        {
            return sourceIsSrgbFormat || sourceIsFloatFormat;
        }

        /// <summary>
        /// Whether the first pass must decode the sampled values from sRGB itself: the sampler hands the shader
        /// linear values only for an sRGB-format texture in the Linear colour space; a floating-point texture holds
        /// linear values already; every other 8-bit texture (WebCamTexture, UNorm render textures, and all textures
        /// in a Gamma-space project) is sampled as the camera's sRGB bytes.
        /// </summary>
        public static bool DecodeInShader(bool sourceIsSrgbFormat, bool sourceIsFloatFormat, bool linearColorSpace)
        {
            if (sourceIsFloatFormat) return false;
            return !(sourceIsSrgbFormat && linearColorSpace);
        }

        /// <summary>
        /// Size, in source texels, of one pixel of the first pass (<paramref name="first"/>) over a region of
        /// <paramref name="regionWidth"/> x <paramref name="regionHeight"/> texels: the footprint whose exact area
        /// average the shader takes (below 2 per axis by construction of <see cref="ChainInto"/>, so at most 3x3 texels).
        /// </summary>
        public static void Footprint(float regionWidth, float regionHeight, BlitSize first, out float texelsX, out float texelsY)
        {
            if (first.Width <= 0 || first.Height <= 0) throw new ArgumentException("first pass must have a positive size");
            texelsX = regionWidth / first.Width;
            texelsY = regionHeight / first.Height;
        }

        /// <summary>The largest frame side the native library accepts (envlight_estimate: 16..=8192).</summary>
        public const int MaxNativeSide = 8192;

        /// <summary>
        /// The readback size when the linear-light shader is unavailable: the region itself, unresampled (a blit at
        /// texel centres is an exact copy), so no average of encoded bytes is ever taken on the GPU; the native
        /// library box-filters it in linear light. False when the region is larger than the native library accepts.
        /// </summary>
        public static bool FallbackSize(float regionWidth, float regionHeight, out BlitSize size)
        {
            int w = Math.Max(MinSide, (int)Math.Round(regionWidth)), h = Math.Max(MinSide, (int)Math.Round(regionHeight));
            size = new BlitSize(w, h);
            return w <= MaxNativeSide && h <= MaxNativeSide;
        }
    }
}
