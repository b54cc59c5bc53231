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
    /// temporary RenderTextures and reads the result back with AsyncGPUReadback as RGBA32 sRGB bytes.
    /// Never blocks the main thread. Follows <see cref="DownscalePlan"/>: the source region's aspect is
    /// kept, the size shrinks by a box pyramid, and every average is taken in LINEAR light in both
    /// colour spaces (EnvLightLinearDownsample.shader: pass 0 decodes the source when the sampler does
    /// not and averages each footprint exactly, half-float levels halve, pass 1 encodes to sRGB), so a
    /// small lamp keeps its energy. Without that shader (not found, not supported, no half-float render
    /// textures) the region is read back unresampled and the native library filters it.
    /// Rows arrive bottom row first (Unity texture convention). Requests and their completion
    /// callbacks are pooled: no allocation per frame.
    /// </summary>
    public sealed class GpuFrameDownscaler
    {
        /// <summary>Resources path of the linear-light downscale shader (Runtime/Resources/EnvLightLinearDownsample.shader).</summary>
        public const string ShaderResource = "EnvLightLinearDownsample";
        const int BoxPass = 0, EncodePass = 1;

        static readonly int s_UvTransform = Shader.PropertyToID("_EnvLightUvTransform");
        static readonly int s_Footprint = Shader.PropertyToID("_EnvLightFootprint");
        static readonly int s_DecodeSrgb = Shader.PropertyToID("_EnvLightDecodeSrgb");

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
        Material m_Material;
        bool m_ShaderLooked;
        string m_FallbackReason;

        /// <summary>Number of readbacks requested and not yet completed.</summary>
        public int inFlight { get { return m_InFlight; } }

        public static bool isSupported { get { return SystemInfo.supportsAsyncGPUReadback; } }

        /// <summary>
        /// Null while frames are downscaled in linear light on the GPU; otherwise why they are read back at full size
        /// (the manager logs it once). Known after the first <see cref="Request"/>.
        /// </summary>
        public string fallbackReason { get { return m_FallbackReason; } }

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

            // uv transform of the first pass: output uv -> source uv; a negative scale mirrors the region back.
            var scale = new Vector2(uvRect.width, uvRect.height);
            var offset = new Vector2(uvRect.x, uvRect.y);
            if (flipHorizontally) { scale.x = -scale.x; offset.x += uvRect.width; }
            if (flipVertically) { scale.y = -scale.y; offset.y += uvRect.height; }

            var format = source.graphicsFormat;
            bool srgbSource = GraphicsFormatUtility.IsSRGBFormat(format), floatSource = GraphicsFormatUtility.IsHDRFormat(format);
            RenderTexture result;
            BlitSize size;
            if (LinearMaterial() != null)
            {
                size = DownscalePlan.ReadbackSize(regionW, regionH, maxSide);
                result = LinearDownscale(source, regionW, regionH, size, scale, offset,
                    DownscalePlan.DecodeInShader(srgbSource, floatSource, QualitySettings.activeColorSpace == ColorSpace.Linear));
            }
            else
            {
                // No linear-light shader: copy the region unresampled (texel centres, so no average is taken) into a
                // target that keeps the source's sRGB bytes; the native library box-filters it in linear light.
                if (!DownscalePlan.FallbackSize(regionW, regionH, out size)) return false;
                result = Temporary(size, RenderTextureFormat.ARGB32, DownscalePlan.TargetIsSrgb(srgbSource, floatSource));
                Graphics.Blit(source, result, scale, offset);
            }

            var p = m_Free.Count > 0 ? m_Free.Pop() : new Pending();
            p.Owner = this; p.Target = result; p.Width = size.Width; p.Height = size.Height; p.Context = context; p.Receiver = receiver;
            m_InFlight++;
            AsyncGPUReadback.Request(result, 0, TextureFormat.RGBA32, p.Callback);
            return true;
        }

        /// <summary>Pass 0 into a half-float level, plain halvings between half-float levels, pass 1 into the 8-bit target.</summary>
        RenderTexture LinearDownscale(Texture source, float regionW, float regionH, BlitSize size, Vector2 scale, Vector2 offset, bool decode)
        {
            int passes = DownscalePlan.ChainInto(regionW, regionH, size, m_Chain);
            float fx, fy;
            DownscalePlan.Footprint(regionW, regionH, m_Chain[0], out fx, out fy);
            m_Material.SetVector(s_UvTransform, new Vector4(scale.x, scale.y, offset.x, offset.y));
            m_Material.SetVector(s_Footprint, new Vector4(fx, fy, 0f, 0f));
            m_Material.SetFloat(s_DecodeSrgb, decode ? 1f : 0f);
            RenderTexture current = Temporary(m_Chain[0], RenderTextureFormat.ARGBHalf, false);
            Graphics.Blit(source, current, m_Material, BoxPass);
            // The last level is written by the encode pass: as a halving of the level above it, or as a 1:1 copy of
            // the first level when the region needed no halving.
            int halvings = passes - 1;
            for (int i = 1; i < halvings; i++)
            {
                var next = Temporary(m_Chain[i], RenderTextureFormat.ARGBHalf, false);
                Graphics.Blit(current, next);
                RenderTexture.ReleaseTemporary(current);   // commands are queued in order; the pool may hand it out again
                current = next;
            }
            var result = Temporary(size, RenderTextureFormat.ARGB32, false);
            Graphics.Blit(current, result, m_Material, EncodePass);
            RenderTexture.ReleaseTemporary(current);
            return result;
        }

        /// <summary>The material of the linear-light shader, or null (with <see cref="fallbackReason"/> set) when it cannot run here.</summary>
        Material LinearMaterial()
        {
            if (m_Material != null || m_ShaderLooked) return m_Material;
            m_ShaderLooked = true;
            var shader = Resources.Load<Shader>(ShaderResource);
            if (shader == null) m_FallbackReason = "the shader Resources/" + ShaderResource + " is not in the build";
            else if (!shader.isSupported) m_FallbackReason = "the shader " + shader.name + " is not supported on this GPU";
            else if (!SystemInfo.SupportsRenderTextureFormat(RenderTextureFormat.ARGBHalf)) m_FallbackReason = "this GPU cannot render to half-float textures";
            else m_Material = new Material(shader) { hideFlags = HideFlags.HideAndDontSave };
            return m_Material;
        }

        /// <summary>Destroys the material (the manager calls it when it is disabled); pending readbacks still complete.</summary>
        public void Release()
        {
            if (m_Material != null) UnityEngine.Object.Destroy(m_Material);
            m_Material = null;
            m_ShaderLooked = false;
            m_FallbackReason = null;
        }

        static RenderTexture Temporary(BlitSize s, RenderTextureFormat format, bool srgb)
        {
            var desc = new RenderTextureDescriptor(s.Width, s.Height, format, 0);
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
