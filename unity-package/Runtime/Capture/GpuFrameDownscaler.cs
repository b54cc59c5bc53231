using System;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// Downscales a texture (or a UV sub-rectangle of it) on the GPU with Graphics.Blit into a pooled
    /// temporary RenderTexture, then reads it back with AsyncGPUReadback as RGBA32. Never blocks the
    /// main thread. The readback data (Unity-owned memory) must be copied inside the callback.
    /// Rows arrive bottom row first (Unity texture convention), sRGB-encoded.
    /// </summary>
    public sealed class GpuFrameDownscaler
    {
        int m_InFlight;

        /// <summary>Number of readbacks requested and not yet completed.</summary>
        public int inFlight { get { return m_InFlight; } }

        public static bool isSupported { get { return SystemInfo.supportsAsyncGPUReadback; } }

        /// <summary>
        /// Blits <paramref name="uvRect"/> of <paramref name="source"/> (optionally mirrored) into a
        /// width x height RGBA32 sRGB target and requests its readback. <paramref name="onDone"/> runs
        /// on the main thread with (success, data, width, height, error); data is only valid during the call.
        /// </summary>
        public bool Request(Texture source, Rect uvRect, bool flipHorizontally, bool flipVertically, int width, int height,
            Action<bool, NativeArray<byte>, int, int, string> onDone)
        {
            if (source == null || onDone == null || width < 16 || height < 16) return false;
            if (!isSupported) return false;

            var desc = new RenderTextureDescriptor(width, height, RenderTextureFormat.ARGB32, 0);
            desc.sRGB = true;          // store sRGB-encoded bytes, as a camera frame is
            desc.useMipMap = false;
            desc.autoGenerateMips = false;
            desc.msaaSamples = 1;
            var rt = RenderTexture.GetTemporary(desc);
            rt.filterMode = FilterMode.Bilinear;

            // Blit samples source at uv * scale + offset; a negative scale mirrors.
            var scale = new Vector2(uvRect.width, uvRect.height);
            var offset = new Vector2(uvRect.x, uvRect.y);
            if (flipHorizontally) { scale.x = -scale.x; offset.x += uvRect.width; }
            if (flipVertically) { scale.y = -scale.y; offset.y += uvRect.height; }
            Graphics.Blit(source, rt, scale, offset);

            m_InFlight++;
            AsyncGPUReadback.Request(rt, 0, TextureFormat.RGBA32, request =>
            {
                m_InFlight--;
                try
                {
                    if (request.hasError)
                        onDone(false, default(NativeArray<byte>), width, height, "AsyncGPUReadback failed");
                    else
                        onDone(true, request.GetData<byte>(), width, height, null);
                }
                finally
                {
                    RenderTexture.ReleaseTemporary(rt);
                }
            });
            return true;
        }

        /// <summary>The readback size for a source: landscape targets for landscape sources, portrait otherwise.</summary>
        public static Vector2Int ReadbackSize(Texture source, Vector2Int landscape)
        {
            int a = Mathf.Max(landscape.x, landscape.y), b = Mathf.Min(landscape.x, landscape.y);
            if (source != null && source.height > source.width) return new Vector2Int(b, a);
            return new Vector2Int(a, b);
        }
    }
}
