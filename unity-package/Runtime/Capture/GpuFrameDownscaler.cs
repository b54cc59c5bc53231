using System;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Experimental.Rendering;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>What the manager attaches to a readback so it knows, on completion, what the pixels were.</summary>
    public struct FrameContext
    {
        /// <summary>0 = the global estimate, else a probe target's stream.</summary>
        public int tag;
        /// <summary>Camera-to-world rotation of the image (or crop) axes.</summary>
        public Quaternion rotation;
        public double timestamp;
        /// <summary>Relative exposure of the frame (EnvLightFrameInfo.exposure); 0 = unknown.</summary>
        public float exposure;
    }

    /// <summary>Receives finished readbacks on the main thread; <paramref name="data"/> is valid only during the call.</summary>
    public interface IReadbackReceiver
    {
        void OnReadback(FrameContext context, bool success, NativeArray<byte> data, int width, int height, string error);
    }

    /// <summary>
    /// Downscales a texture (or a UV sub-rectangle of it) on the GPU with Graphics.Blit into pooled
    /// temporary RenderTextures and reads the result back with AsyncGPUReadback as RGBA32. Never blocks
    /// the main thread. Follows <see cref="DownscalePlan"/>: the source region's aspect is kept, the
    /// size shrinks by a box pyramid (no aliasing of small lamps), and the render textures' sRGB flag
    /// follows the source so the bytes read back are the camera's sRGB values (not encoded twice).
    /// Rows arrive bottom row first (Unity texture convention). Requests and their completion
    /// callbacks are pooled: no allocation per frame.
    /// </summary>
    public sealed class GpuFrameDownscaler
    {
        sealed class Pending
        {
            public readonly Action<AsyncGPUReadbackRequest> Callback;
            public GpuFrameDownscaler Owner;
            public RenderTexture Target;
            public int Width, Height;
            public FrameContext Context;
            public IReadbackReceiver Receiver;
            public Pending() { Callback = Complete; }

            void Complete(AsyncGPUReadbackRequest request)
            {
                var owner = Owner;
                var rt = Target; var receiver = Receiver; var ctx = Context; int w = Width, h = Height;
                Target = null; Receiver = null;
                owner.m_InFlight--;
                owner.m_Free.Push(this);
                try
                {
                    if (request.hasError) receiver.OnReadback(ctx, false, default(NativeArray<byte>), w, h, "AsyncGPUReadback failed");
                    else receiver.OnReadback(ctx, true, request.GetData<byte>(), w, h, null);
                }
                finally
                {
                    RenderTexture.ReleaseTemporary(rt);
                }
            }
        }

        readonly System.Collections.Generic.Stack<Pending> m_Free = new System.Collections.Generic.Stack<Pending>();
        readonly BlitSize[] m_Chain = new BlitSize[DownscalePlan.MaxPasses];
        int m_InFlight;

        /// <summary>Number of readbacks requested and not yet completed.</summary>
        public int inFlight { get { return m_InFlight; } }

        public static bool isSupported { get { return SystemInfo.supportsAsyncGPUReadback; } }

        /// <summary>
        /// Blits <paramref name="uvRect"/> of <paramref name="source"/> (mirrored back when the source is
        /// mirrored) down to at most <paramref name="maxSide"/> pixels on the long side, keeping its aspect,
        /// and requests the readback. <paramref name="receiver"/> gets (context, success, data, width, height).
        /// Returns false (and requests nothing) when the source cannot be read.
        /// </summary>
        public bool Request(Texture source, Rect uvRect, bool flipHorizontally, bool flipVertically, int maxSide,
            FrameContext context, IReadbackReceiver receiver)
        {
            if (source == null || receiver == null || !isSupported) return false;
            float regionW = uvRect.width * source.width, regionH = uvRect.height * source.height;
            if (!(regionW >= 1f) || !(regionH >= 1f)) return false;
            var size = DownscalePlan.ReadbackSize(regionW, regionH, maxSide);
            int passes = DownscalePlan.ChainInto(regionW, regionH, size, m_Chain);
            var format = source.graphicsFormat;
            bool srgb = DownscalePlan.TargetIsSrgb(GraphicsFormatUtility.IsSRGBFormat(format), GraphicsFormatUtility.IsHDRFormat(format));

            // First pass samples the region; a negative scale mirrors it back.
            var scale = new Vector2(uvRect.width, uvRect.height);
            var offset = new Vector2(uvRect.x, uvRect.y);
            if (flipHorizontally) { scale.x = -scale.x; offset.x += uvRect.width; }
            if (flipVertically) { scale.y = -scale.y; offset.y += uvRect.height; }
            RenderTexture current = Temporary(m_Chain[0], srgb);
            Graphics.Blit(source, current, scale, offset);
            for (int i = 1; i < passes; i++)
            {
                var next = Temporary(m_Chain[i], srgb);
                Graphics.Blit(current, next);
                RenderTexture.ReleaseTemporary(current);   // commands are queued in order; the pool may hand it out again
                current = next;
            }

            var p = m_Free.Count > 0 ? m_Free.Pop() : new Pending();
            p.Owner = this; p.Target = current; p.Width = size.Width; p.Height = size.Height; p.Context = context; p.Receiver = receiver;
            m_InFlight++;
            AsyncGPUReadback.Request(current, 0, TextureFormat.RGBA32, p.Callback);
            return true;
        }

        static RenderTexture Temporary(BlitSize s, bool srgb)
        {
            var desc = new RenderTextureDescriptor(s.Width, s.Height, RenderTextureFormat.ARGB32, 0);
            desc.sRGB = srgb;
            desc.useMipMap = false;
            desc.autoGenerateMips = false;
            desc.msaaSamples = 1;
            var rt = RenderTexture.GetTemporary(desc);
            rt.filterMode = FilterMode.Bilinear;    // exact halvings + bilinear = 2x2 box filter
            return rt;
        }
    }
}
