// UNITY ENGINE STAND-IN (see ../README.md): textures, a CPU model of Graphics.Blit and
// AsyncGPUReadback, lights, renderers, RenderSettings, cameras, webcams. Textures hold their texels
// as the stored values (bottom row first): 8-bit formats quantised to k/255, half-float formats
// rounded to half precision. Blit samples bilinearly at texel centres (clamp); as Unity's GPU path
// does, the sampler decodes sRGB-format textures and writing encodes into sRGB render textures in
// the Linear colour space ONLY (Gamma space converts nothing), and floating-point formats are never
// converted. A Blit with a Material runs the shader's C# model (StubControl.CreateShader), because
// the stand-in cannot run HLSL. AsyncGPUReadback copies the stored bytes and completes when a test
// calls StubControl.CompleteReadbacks() (as a later frame would).
#pragma warning disable 67, 649, 169
using System;
using System.Collections.Generic;
using UnityEngine.Experimental.Rendering;

namespace UnityEngine
{
    public enum FilterMode { Point = 0, Bilinear = 1, Trilinear = 2 }
    public enum TextureFormat { RGBA32 = 4, ARGB32 = 5, RGBAHalf = 17 }
    public enum RenderTextureFormat { ARGB32 = 0, ARGBHalf = 2 }
    public enum ColorSpace { Uninitialized = -1, Gamma = 0, Linear = 1 }
    public enum PrimitiveType { Sphere = 0, Capsule = 1, Cylinder = 2, Cube = 3, Plane = 4, Quad = 5 }
    public enum LightType { Spot = 0, Directional = 1, Point = 2 }
    public enum TextAnchor { UpperLeft = 0, UpperCenter = 1, MiddleCenter = 4 }
    public enum CubemapFace { Unknown = -1, PositiveX = 0, NegativeX = 1, PositiveY = 2, NegativeY = 3, PositiveZ = 4, NegativeZ = 5 }

    public class Texture : Object
    {
        internal int m_Width, m_Height;
        internal float[] m_Texels;                // RGBA stored values, bottom row first
        internal GraphicsFormat m_Format = GraphicsFormat.R8G8B8A8_SRGB;

        protected Texture() { }

        public virtual int width { get { return m_Width; } set { throw new NotSupportedException("width is read-only for this texture"); } }
        public virtual int height { get { return m_Height; } set { throw new NotSupportedException("height is read-only for this texture"); } }
        public FilterMode filterMode { get; set; } = FilterMode.Bilinear;
        public virtual GraphicsFormat graphicsFormat { get { return m_Format; } }
        public bool isDataSRGB { get { return GraphicsFormatUtility.IsSRGBFormat(m_Format); } }

        internal bool IsFloat { get { return GraphicsFormatUtility.IsHDRFormat(m_Format); } }
        internal void Allocate(int w, int h) { m_Width = w; m_Height = h; m_Texels = new float[w * h * 4]; }

        /// <summary>Stores a value as the texture's format would: quantised to 8 bits, or rounded to half precision.</summary>
        internal float Quantise(float v)
        {
            if (IsFloat) return HalfPrecision(v);
            return (float)Math.Round(Math.Min(1f, Math.Max(0f, v)) * 255f) / 255f;
        }

        static float HalfPrecision(float v)
        {
            if (v == 0f || float.IsNaN(v) || float.IsInfinity(v)) return v;
            int e = (int)Math.Floor(Math.Log(Math.Abs(v), 2.0));
            double step = Math.Pow(2.0, Math.Max(e, -14) - 10);      // 10 mantissa bits; subnormals below 2^-14
            return (float)(Math.Round(v / step) * step);
        }

        internal void SetBytes(byte[] rgba) { for (int i = 0; i < rgba.Length; i++) m_Texels[i] = rgba[i] / 255f; }

        internal byte[] Bytes()
        {
            if (IsFloat) throw new NotSupportedException("stand-in: the bytes of a float texture");
            var b = new byte[m_Texels.Length];
            for (int i = 0; i < b.Length; i++) b[i] = (byte)Math.Round(Math.Min(1f, Math.Max(0f, m_Texels[i])) * 255f);
            return b;
        }
    }

    public sealed class Texture2D : Texture
    {
        public Texture2D(int width, int height, TextureFormat textureFormat, bool mipChain) : this(width, height, textureFormat, mipChain, false) { }
        public Texture2D(int width, int height, TextureFormat textureFormat, bool mipChain, bool linear)
        {
            Allocate(width, height);
            m_Format = textureFormat == TextureFormat.RGBAHalf ? GraphicsFormat.R16G16B16A16_SFloat : linear ? GraphicsFormat.R8G8B8A8_UNorm : GraphicsFormat.R8G8B8A8_SRGB;
        }
        public void SetPixels32(Color32[] colors)
        {
            if (colors.Length != m_Width * m_Height) throw new ArgumentException("SetPixels32 called with invalid number of pixels in the array");
            for (int i = 0; i < colors.Length; i++) { m_Texels[4 * i] = colors[i].r / 255f; m_Texels[4 * i + 1] = colors[i].g / 255f; m_Texels[4 * i + 2] = colors[i].b / 255f; m_Texels[4 * i + 3] = colors[i].a / 255f; }
        }
        public void Apply(bool updateMipmaps) { }
    }

    /// <summary>
    /// A cube map holding each (level, face) as the raw bytes SetPixelData gave it (RGBAHalf only: what the
    /// package writes). As Unity does, SetPixelData needs the whole level of the face from sourceDataStartIndex on.
    /// </summary>
    public sealed class Cubemap : Texture
    {
        readonly int m_Mips;
        readonly byte[][] m_Data;
        int m_Applies;

        public Cubemap(int width, TextureFormat format, int mipCount)
        {
            if (format != TextureFormat.RGBAHalf) throw new NotSupportedException("stand-in: RGBAHalf cube maps only");
            if (width <= 0) throw new ArgumentException("Failed to create Cubemap: invalid width");
            int full = 1;
            while ((width >> full) > 0) full++;
            m_Mips = mipCount <= 0 || mipCount > full ? full : mipCount;
            m_Width = m_Height = width;
            m_Format = GraphicsFormat.R16G16B16A16_SFloat;
            m_Data = new byte[6 * m_Mips][];
        }

        public void SetPixelData<T>(T[] data, int mipLevel, CubemapFace face, int sourceDataStartIndex = 0)
        {
            if (typeof(T) != typeof(byte)) throw new NotSupportedException("stand-in: byte data only");
            if (sourceDataStartIndex < 0) throw new ArgumentException("SetPixelData: sourceDataStartIndex cannot be less than 0.");
            if (data == null || data.Length == 0) throw new ArgumentException("No texture data provided to SetPixelData.");
            if (mipLevel < 0 || mipLevel >= m_Mips || (int)face < 0 || (int)face > 5) throw new ArgumentException("SetPixelData: no such mip level or face");
            int s = Math.Max(1, m_Width >> mipLevel), need = s * s * 8;
            var bytes = (byte[])(object)data;
            if (bytes.Length - sourceDataStartIndex < need) throw new ArgumentException("SetPixelData: not enough data for the mip level");
            var level = new byte[need];
            Array.Copy(bytes, sourceDataStartIndex, level, 0, need);
            m_Data[mipLevel * 6 + (int)face] = level;
        }

        public void Apply(bool updateMipmaps, bool makeNoLongerReadable)
        {
            if (updateMipmaps) throw new NotSupportedException("stand-in: the package writes every level itself");
            m_Applies++;
        }

        /// <summary>Test hook: the bytes of a (level, face) last set, or null.</summary>
        public byte[] StubLevelData(int mipLevel, CubemapFace face) { return m_Data[mipLevel * 6 + (int)face]; }
        /// <summary>Test hook: mip levels, and Apply calls so far.</summary>
        public int StubMipCount() { return m_Mips; }
        public int StubApplies() { return m_Applies; }
    }

    public struct RenderTextureDescriptor
    {
        public RenderTextureDescriptor(int width, int height, RenderTextureFormat colorFormat, int depthBufferBits) : this()
        {
            this.width = width; this.height = height; this.colorFormat = colorFormat; msaaSamples = 1;
        }
        public int width { get; set; }
        public int height { get; set; }
        public RenderTextureFormat colorFormat { get; set; }
        public bool sRGB { get; set; }
        public bool useMipMap { get; set; }
        public bool autoGenerateMips { get; set; }
        public int msaaSamples { get; set; }
    }

    public class RenderTexture : Texture
    {
        internal bool m_Temporary, m_Released;
        internal bool m_Srgb;

        public RenderTexture(RenderTextureDescriptor desc)
        {
            Allocate(desc.width, desc.height);
            m_Srgb = desc.sRGB && desc.colorFormat != RenderTextureFormat.ARGBHalf;
            m_Format = desc.colorFormat == RenderTextureFormat.ARGBHalf ? GraphicsFormat.R16G16B16A16_SFloat : m_Srgb ? GraphicsFormat.R8G8B8A8_SRGB : GraphicsFormat.R8G8B8A8_UNorm;
        }
        public bool sRGB { get { return m_Srgb; } }
        public static RenderTexture GetTemporary(RenderTextureDescriptor desc)
        {
            if (desc.colorFormat == RenderTextureFormat.ARGBHalf && !StubControl.s_SupportsHalf) throw new InvalidOperationException("stand-in: ARGBHalf is not supported on this device");
            var rt = new RenderTexture(desc) { m_Temporary = true };
            StubControl.s_LiveTemporaries++;
            return rt;
        }
        public static void ReleaseTemporary(RenderTexture temp)
        {
            if (temp == null) return;
            if (!temp.m_Temporary || temp.m_Released) throw new InvalidOperationException("RenderTexture.ReleaseTemporary on a texture that is not a live temporary");
            temp.m_Released = true;
            StubControl.s_LiveTemporaries--;
        }
    }

    public class Graphics
    {
        public static void Blit(Texture source, RenderTexture dest) { Blit(source, dest, new Vector2(1, 1), new Vector2(0, 0)); }

        /// <summary>dest(uv) = source(uv * scale + offset), bilinear, clamp; sRGB decode/encode in the Linear colour space.</summary>
        public static void Blit(Texture source, RenderTexture dest, Vector2 scale, Vector2 offset)
        {
            var sampler = StubControl.SamplerFor(source, dest);
            Run(dest, (u, v) => sampler.Sample(new Vector2((float)(u * scale.x + offset.x), (float)(v * scale.y + offset.y))));
        }

        /// <summary>Runs pass <paramref name="pass"/> of the material's shader (its C# model) for every pixel of <paramref name="dest"/>, _MainTex = source.</summary>
        public static void Blit(Texture source, RenderTexture dest, Material mat, int pass)
        {
            if (mat == null || mat.shader == null) throw new ArgumentNullException("mat");
            var fragment = mat.shader.m_Fragment;
            if (fragment == null) throw new InvalidOperationException("stand-in shader '" + mat.shader.name + "' has no C# model (StubControl.CreateShader)");
            var sampler = StubControl.SamplerFor(source, dest);
            Run(dest, (u, v) => fragment(mat, pass, sampler, new Vector2((float)u, (float)v)));
        }

        static void Run(RenderTexture dest, Func<double, double, Vector4> shade)
        {
            if (dest.m_Released) throw new InvalidOperationException("Blit into a released temporary RenderTexture");
            bool encode = QualitySettings.activeColorSpace == ColorSpace.Linear && dest.m_Srgb;
            int dw = dest.m_Width, dh = dest.m_Height;
            var dst = dest.m_Texels;
            for (int y = 0; y < dh; y++)
                for (int x = 0; x < dw; x++)
                {
                    var c = shade((x + 0.5) / dw, (y + 0.5) / dh);
                    int o = (y * dw + x) * 4;
                    dst[o] = dest.Quantise(encode ? Mathf.LinearToGammaSpace(Math.Max(0f, c.x)) : c.x);
                    dst[o + 1] = dest.Quantise(encode ? Mathf.LinearToGammaSpace(Math.Max(0f, c.y)) : c.y);
                    dst[o + 2] = dest.Quantise(encode ? Mathf.LinearToGammaSpace(Math.Max(0f, c.z)) : c.z);
                    dst[o + 3] = dest.Quantise(c.w);
                }
            StubControl.s_Blits++;
        }
    }

    public sealed class SystemInfo
    {
        public static bool supportsAsyncGPUReadback { get { return StubControl.s_SupportsReadback; } }
        public static bool SupportsRenderTextureFormat(RenderTextureFormat format) { return format != RenderTextureFormat.ARGBHalf || StubControl.s_SupportsHalf; }
    }

    public sealed class QualitySettings : Object
    {
        QualitySettings() { }
        public static ColorSpace activeColorSpace { get { return StubControl.s_ColorSpace; } }
    }

    public class Material : Object
    {
        readonly Dictionary<int, Vector4> m_Vectors = new Dictionary<int, Vector4>();
        readonly Dictionary<int, float> m_Floats = new Dictionary<int, float>();
        public Material(Shader shader) { this.shader = shader; }
        public Material(Material source)
        {
            shader = source.shader; color = source.color;
            foreach (var kv in source.m_Vectors) m_Vectors[kv.Key] = kv.Value;
            foreach (var kv in source.m_Floats) m_Floats[kv.Key] = kv.Value;
        }
        public Shader shader { get; set; }
        public Color color { get; set; }
        public void SetVector(int nameID, Vector4 value) { m_Vectors[nameID] = value; }
        public Vector4 GetVector(int nameID) { Vector4 v; m_Vectors.TryGetValue(nameID, out v); return v; }
        public void SetFloat(int nameID, float value) { m_Floats[nameID] = value; }
        public float GetFloat(int nameID) { float v; m_Floats.TryGetValue(nameID, out v); return v; }
    }

    /// <summary>Shaders exist only as StubControl.CreateShader makes them (a name and a C# model of the fragment program).</summary>
    public sealed class Shader : Object
    {
        internal StubFragment m_Fragment;
        internal bool m_Supported = true;
        internal Shader() { }

        static readonly Dictionary<string, int> s_Ids = new Dictionary<string, int>();
        public static int PropertyToID(string name)
        {
            lock (s_Ids) { int id; if (!s_Ids.TryGetValue(name, out id)) { id = s_Ids.Count + 1; s_Ids[name] = id; } return id; }
        }
        public bool isSupported { get { return m_Supported; } }
    }

    public sealed class MaterialPropertyBlock
    {
        internal readonly Dictionary<int, Vector4> m_Vectors = new Dictionary<int, Vector4>();
        public bool isEmpty { get { return m_Vectors.Count == 0; } }
        public void SetVector(int nameID, Vector4 value) { m_Vectors[nameID] = value; }
        public Vector4 GetVector(int nameID) { Vector4 v; m_Vectors.TryGetValue(nameID, out v); return v; }
        internal void CopyFrom(MaterialPropertyBlock o) { m_Vectors.Clear(); if (o != null) foreach (var kv in o.m_Vectors) m_Vectors[kv.Key] = kv.Value; }
    }

    public sealed class Light : Behaviour
    {
        public LightType type { get; set; } = LightType.Directional;
        public Color color { get; set; } = new Color(1f, 1f, 1f, 1f);
        public float intensity { get; set; } = 1f;
        public bool useColorTemperature { get; set; }
        public float colorTemperature { get; set; } = 6570f;
    }

    /// <summary>A reflection probe: only the state the package sets (no rendering).</summary>
    public sealed class ReflectionProbe : Behaviour
    {
        public Vector3 size { get; set; } = new Vector3(10f, 10f, 10f);
        public float intensity { get; set; } = 1f;
        public Rendering.ReflectionProbeMode mode { get; set; } = Rendering.ReflectionProbeMode.Baked;
        public int importance { get; set; } = 1;
        public Texture customBakedTexture { get; set; }
    }

    public class Renderer : Component
    {
        MaterialPropertyBlock m_Block;
        public Rendering.LightProbeUsage lightProbeUsage { get; set; } = Rendering.LightProbeUsage.BlendProbes;
        public Rendering.ShadowCastingMode shadowCastingMode { get; set; } = Rendering.ShadowCastingMode.On;
        public bool enabled { get; set; } = true;
        public Material sharedMaterial { get; set; }
        /// <summary>World bounds: a unit cube under the transform.</summary>
        public Bounds bounds { get { return new Bounds(transform.position, transform.lossyScale); } }
        public bool HasPropertyBlock() { return m_Block != null && !m_Block.isEmpty; }
        public void GetPropertyBlock(MaterialPropertyBlock properties) { properties.CopyFrom(m_Block); }
        public void SetPropertyBlock(MaterialPropertyBlock properties)
        {
            if (properties == null) { m_Block = null; return; }
            if (m_Block == null) m_Block = new MaterialPropertyBlock();
            m_Block.CopyFrom(properties);
        }
    }

    public class MeshRenderer : Renderer { }
    public sealed class MeshFilter : Component { }
    public class Collider : Component { }
    public class BoxCollider : Collider { }
    public class SphereCollider : Collider { }

    public sealed class Font : Object
    {
        public Material material { get; set; }
    }

    public sealed class TextMesh : Component
    {
        public string text { get; set; }
        public Font font { get; set; }
        public int fontSize { get; set; }
        public float characterSize { get; set; }
        public TextAnchor anchor { get; set; }
        public Color color { get; set; }
    }

    public sealed class RenderSettings : Object
    {
        RenderSettings() { }
        public static Rendering.AmbientMode ambientMode { get { return StubControl.s_AmbientMode; } set { StubControl.s_AmbientMode = value; } }
        public static Rendering.SphericalHarmonicsL2 ambientProbe { get { return StubControl.s_AmbientProbe; } set { StubControl.s_AmbientProbe = value; } }
    }

    public sealed class Camera : Behaviour
    {
        public static Camera main
        {
            get
            {
                foreach (var c in StubControl.FindAll<Camera>()) if (c.isActiveAndEnabled && c.gameObject.CompareTag("MainCamera")) return c;
                return null;
            }
        }
    }

    public struct WebCamDevice
    {
        internal string m_Name;
        internal bool m_FrontFacing;
        public string name { get { return m_Name; } }
        public bool isFrontFacing { get { return m_FrontFacing; } }
    }

    public sealed class WebCamTexture : Texture
    {
        public WebCamTexture(string deviceName, int requestedWidth, int requestedHeight, int requestedFPS)
        {
            m_DeviceName = deviceName;
            Allocate(16, 16);
            m_Format = GraphicsFormat.R8G8B8A8_UNorm;
        }
        string m_DeviceName;
        public string deviceName { get { return m_DeviceName; } set { m_DeviceName = value; } }
        public static WebCamDevice[] devices { get { return StubControl.s_WebCamDevices; } }
        public void Play() { isPlaying = true; }
        public void Stop() { isPlaying = false; }
        public bool isPlaying { get; private set; }
        public bool didUpdateThisFrame { get; internal set; }
        public int videoRotationAngle { get; internal set; }
        public bool videoVerticallyMirrored { get; internal set; }
    }

    public sealed class Gizmos
    {
        public static Color color { get; set; }
        public static void DrawRay(Vector3 from, Vector3 direction) { }
    }
}

namespace UnityEngine.Experimental.Rendering
{
    public enum GraphicsFormat
    {
        None = 0, R8G8B8A8_SRGB = 4, R8G8B8A8_UNorm = 8, R16G16B16A16_SFloat = 48, R32G32B32A32_SFloat = 52,
        B8G8R8A8_SRGB = 57, B8G8R8A8_UNorm = 59,
    }

    public static class GraphicsFormatUtility
    {
        public static bool IsSRGBFormat(GraphicsFormat format) { return format == GraphicsFormat.R8G8B8A8_SRGB || format == GraphicsFormat.B8G8R8A8_SRGB; }
        public static bool IsHDRFormat(GraphicsFormat format) { return format == GraphicsFormat.R16G16B16A16_SFloat || format == GraphicsFormat.R32G32B32A32_SFloat; }
    }
}

namespace UnityEngine.Rendering
{
    public enum AmbientMode { Skybox = 0, Trilight = 1, Flat = 3, Custom = 4 }
    public enum ReflectionProbeMode { Baked = 0, Realtime = 1, Custom = 2 }
    public enum LightProbeUsage { Off = 0, BlendProbes = 1, UseProxyVolume = 2, CustomProvided = 4 }
    public enum ShadowCastingMode { Off = 0, On = 1, TwoSided = 2, ShadowsOnly = 3 }

    public abstract class RenderPipelineAsset : ScriptableObject
    {
        protected abstract RenderPipeline CreatePipeline();
    }

    public abstract class RenderPipeline { }

    public sealed class GraphicsSettings : Object
    {
        GraphicsSettings() { }
        public static bool lightsUseLinearIntensity { get; set; }
        public static RenderPipelineAsset currentRenderPipeline { get { return StubControl.s_Pipeline; } }
    }

    public struct AsyncGPUReadbackRequest
    {
        internal byte[] m_Data;
        internal bool m_Error;
        public bool hasError { get { return m_Error; } }
        public bool done { get { return true; } }
        public Unity.Collections.NativeArray<T> GetData<T>(int layer = 0) where T : struct
        {
            if (typeof(T) != typeof(byte)) throw new NotSupportedException("stand-in readback holds bytes");
            return (Unity.Collections.NativeArray<T>)(object)new Unity.Collections.NativeArray<byte>(m_Data, Unity.Collections.Allocator.None);
        }
    }

    public static class AsyncGPUReadback
    {
        /// <summary>Copies the texture's bytes now (GPU order) and calls back from StubControl.CompleteReadbacks().</summary>
        public static AsyncGPUReadbackRequest Request(Texture src, int mipIndex, TextureFormat dstFormat, Action<AsyncGPUReadbackRequest> callback)
        {
            var rt = src as RenderTexture;
            if (rt != null && rt.m_Released) throw new InvalidOperationException("readback of a released temporary RenderTexture");
            var req = new AsyncGPUReadbackRequest { m_Data = src.Bytes() };
            StubControl.s_Readbacks.Add(new KeyValuePair<AsyncGPUReadbackRequest, Action<AsyncGPUReadbackRequest>>(req, callback));
            return req;
        }
    }

    public struct SphericalHarmonicsL2 : IEquatable<SphericalHarmonicsL2>
    {
        float s0_0, s0_1, s0_2, s0_3, s0_4, s0_5, s0_6, s0_7, s0_8, s1_0, s1_1, s1_2, s1_3, s1_4, s1_5, s1_6, s1_7, s1_8, s2_0, s2_1, s2_2, s2_3, s2_4, s2_5, s2_6, s2_7, s2_8;

        public float this[int rgb, int coefficient]
        {
            get
            {
                if (rgb < 0 || rgb > 2 || coefficient < 0 || coefficient > 8) throw new IndexOutOfRangeException();
                switch (rgb * 9 + coefficient)
                {
                    case 0: return s0_0;
                    case 1: return s0_1;
                    case 2: return s0_2;
                    case 3: return s0_3;
                    case 4: return s0_4;
                    case 5: return s0_5;
                    case 6: return s0_6;
                    case 7: return s0_7;
                    case 8: return s0_8;
                    case 9: return s1_0;
                    case 10: return s1_1;
                    case 11: return s1_2;
                    case 12: return s1_3;
                    case 13: return s1_4;
                    case 14: return s1_5;
                    case 15: return s1_6;
                    case 16: return s1_7;
                    case 17: return s1_8;
                    case 18: return s2_0;
                    case 19: return s2_1;
                    case 20: return s2_2;
                    case 21: return s2_3;
                    case 22: return s2_4;
                    case 23: return s2_5;
                    case 24: return s2_6;
                    case 25: return s2_7;
                    case 26: return s2_8;
                    default: throw new IndexOutOfRangeException();
                }
            }
            set
            {
                if (rgb < 0 || rgb > 2 || coefficient < 0 || coefficient > 8) throw new IndexOutOfRangeException();
                switch (rgb * 9 + coefficient)
                {
                    case 0: s0_0 = value; break;
                    case 1: s0_1 = value; break;
                    case 2: s0_2 = value; break;
                    case 3: s0_3 = value; break;
                    case 4: s0_4 = value; break;
                    case 5: s0_5 = value; break;
                    case 6: s0_6 = value; break;
                    case 7: s0_7 = value; break;
                    case 8: s0_8 = value; break;
                    case 9: s1_0 = value; break;
                    case 10: s1_1 = value; break;
                    case 11: s1_2 = value; break;
                    case 12: s1_3 = value; break;
                    case 13: s1_4 = value; break;
                    case 14: s1_5 = value; break;
                    case 15: s1_6 = value; break;
                    case 16: s1_7 = value; break;
                    case 17: s1_8 = value; break;
                    case 18: s2_0 = value; break;
                    case 19: s2_1 = value; break;
                    case 20: s2_2 = value; break;
                    case 21: s2_3 = value; break;
                    case 22: s2_4 = value; break;
                    case 23: s2_5 = value; break;
                    case 24: s2_6 = value; break;
                    case 25: s2_7 = value; break;
                    case 26: s2_8 = value; break;
                    default: throw new IndexOutOfRangeException();
                }
            }
        }
        public void Clear() { this = new SphericalHarmonicsL2(); }
        public void AddAmbientLight(Color color) { this[0, 0] += color.r; this[1, 0] += color.g; this[2, 0] += color.b; }
        public void Evaluate(Vector3[] directions, Color[] results) { throw UnityEngine.Stub.NotUnity(); }
        public bool Equals(SphericalHarmonicsL2 o) { return s0_0 == o.s0_0 && s0_1 == o.s0_1 && s0_2 == o.s0_2 && s0_3 == o.s0_3 && s0_4 == o.s0_4 && s0_5 == o.s0_5 && s0_6 == o.s0_6 && s0_7 == o.s0_7 && s0_8 == o.s0_8 && s1_0 == o.s1_0 && s1_1 == o.s1_1 && s1_2 == o.s1_2 && s1_3 == o.s1_3 && s1_4 == o.s1_4 && s1_5 == o.s1_5 && s1_6 == o.s1_6 && s1_7 == o.s1_7 && s1_8 == o.s1_8 && s2_0 == o.s2_0 && s2_1 == o.s2_1 && s2_2 == o.s2_2 && s2_3 == o.s2_3 && s2_4 == o.s2_4 && s2_5 == o.s2_5 && s2_6 == o.s2_6 && s2_7 == o.s2_7 && s2_8 == o.s2_8; }
        public override bool Equals(object o) { return o is SphericalHarmonicsL2 && Equals((SphericalHarmonicsL2)o); }
        public override int GetHashCode() { return s0_0.GetHashCode() ^ s1_0.GetHashCode() ^ s2_0.GetHashCode(); }
        public static bool operator ==(SphericalHarmonicsL2 a, SphericalHarmonicsL2 b) { return a.Equals(b); }
        public static bool operator !=(SphericalHarmonicsL2 a, SphericalHarmonicsL2 b) { return !a.Equals(b); }
    }

}
