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
// * Colour encoding: a blit decodes an sRGB source when sampling and encodes when writing an sRGB
//   target (Linear colour space only). To keep the camera's sRGB bytes, the target's sRGB flag
//   must follow the source's: a linear-format texture holding sRGB bytes (a WebCamTexture, a
//   UNorm RenderTexture) into an sRGB target would be encoded twice.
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
    }
}
