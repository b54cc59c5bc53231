using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    // Reflections (issue #26): the native world probe's radiance as a prefiltered cube map, written into a
    // ReflectionProbe in Custom mode, so glossy and metallic objects reflect the real room (Built-in RP and URP
    // both read a custom probe's texture). At most ReflectionsPerSecond times a second the global job asks the
    // worker for the cube map (envlight_estimator_cubemap, half floats, after that frame's estimate); the main
    // thread uploads it level by level and face by face with Cubemap.SetPixelData. The library writes Unity's
    // face order and orientation and a mip chain prefiltered for the roughness Unity's shaders read from each
    // level, so nothing is converted here.
    public partial class EnvLightManager
    {
        [Header("Reflections")]
        [Tooltip("Write the world probe's radiance into a reflection probe (Custom mode), for glossy and metallic objects. Needs World Probe.")]
        [SerializeField] bool m_Reflections = true;
        [Tooltip("The reflection probe to drive. Empty = one the manager creates, covering the whole scene, and removes when disabled.")]
        [SerializeField] ReflectionProbe m_ReflectionProbe;
        [Tooltip("Reflection cube maps per second (each is written on the worker thread after an estimate, then uploaded).")]
        [SerializeField] float m_ReflectionsPerSecond = 2f;
        [Tooltip("Face size of the reflection cube map (a power of two, 8..256). 64 holds all 7 mip levels Unity's shaders read (roughness up to 1); 32 has 6, so materials rougher than 0.68 read level 5.")]
        [SerializeField] int m_ReflectionFaceSize = 64;

        readonly FrameBudget m_ReflectionBudget = new FrameBudget(2f);
        Cubemap m_ReflectionCubemap;
        int m_ReflectionMips;
        ReflectionProbe m_OwnReflectionProbe;
        // The assigned probe's state before the manager drove it, restored when the manager stops.
        ReflectionProbe m_DrivenProbe;
        ReflectionProbeMode m_DrivenMode;
        Texture m_DrivenTexture;
        float m_DrivenIntensity;

        /// <summary>Whether the world probe's radiance is written into a reflection probe.</summary>
        public bool reflections { get { return m_Reflections; } set { m_Reflections = value; if (!value) ReleaseReflections(); } }
        /// <summary>The reflection probe driven (null = the manager's own, created on the first cube map).</summary>
        public ReflectionProbe reflectionProbe { get { return m_ReflectionProbe; } set { if (value != m_ReflectionProbe) { ReleaseReflections(); m_ReflectionProbe = value; } } }
        public float reflectionsPerSecond { get { return m_ReflectionsPerSecond; } set { m_ReflectionsPerSecond = Mathf.Max(0f, value); } }
        /// <summary>Face size of the reflection cube map: rounded down to a power of two in 8..256.</summary>
        public int reflectionFaceSize { get { return ReflectionFaceSize(m_ReflectionFaceSize); } set { m_ReflectionFaceSize = value; } }
        /// <summary>The cube map last written into the reflection probe, or null.</summary>
        public Cubemap reflectionCubemap { get { return m_ReflectionCubemap; } }

        /// <summary>A face size the library takes: the largest power of two &lt;= <paramref name="requested"/>, in 8..256.</summary>
        public static int ReflectionFaceSize(int requested)
        {
            int s = 8;
            while (s * 2 <= requested && s * 2 <= Native.CubemapMaxFaceSize) s *= 2;
            return s;
        }

        /// <summary>The face size the next global job should ask a cube map for, 0 for none (the rate, the settings).</summary>
        int NextReflectionFaceSize()
        {
            if (!m_Reflections || !m_WorldProbe) return 0;
            m_ReflectionBudget.MaxPerSecond = m_ReflectionsPerSecond;
            double now = Time.realtimeSinceStartupAsDouble;
            if (!m_ReflectionBudget.IsDue(now)) return 0;
            m_ReflectionBudget.Consume(now);
            return reflectionFaceSize;
        }

        /// <summary>Uploads the output's cube map (if it carries one) and points the reflection probe at it.</summary>
        void ApplyReflections(EstimationOutput o)
        {
            if (!o.HasCubemap || !m_Reflections || o.Cubemap == null) return;
            int size = o.CubemapFaceSize, mips = o.CubemapMipCount;
            if (m_ReflectionCubemap == null || m_ReflectionCubemap.width != size || m_ReflectionMips != mips)
            {
                if (m_ReflectionCubemap != null) Destroy(m_ReflectionCubemap);
                m_ReflectionCubemap = new Cubemap(size, TextureFormat.RGBAHalf, mips);
                m_ReflectionCubemap.name = "EnvLight reflections";
                m_ReflectionMips = mips;
            }
            const int bytesPerTexel = 8;
            for (int m = 0; m < mips; m++)
                for (int f = 0; f < 6; f++)
                    m_ReflectionCubemap.SetPixelData(o.Cubemap, m, (CubemapFace)f, Native.CubemapFaceOffset(size, m, f) * bytesPerTexel);
            m_ReflectionCubemap.Apply(false, false);
            var probe = ReflectionTarget();
            probe.mode = ReflectionProbeMode.Custom;
            probe.customBakedTexture = m_ReflectionCubemap;
            probe.intensity = m_IntensityMultiplier;
        }

        /// <summary>The probe to write into: the assigned one (its state saved for the restore), else the manager's own.</summary>
        ReflectionProbe ReflectionTarget()
        {
            if (m_ReflectionProbe != null)
            {
                if (m_DrivenProbe != m_ReflectionProbe)
                {
                    RestoreDrivenProbe();
                    m_DrivenProbe = m_ReflectionProbe;
                    m_DrivenMode = m_ReflectionProbe.mode;
                    m_DrivenTexture = m_ReflectionProbe.customBakedTexture;
                    m_DrivenIntensity = m_ReflectionProbe.intensity;
                }
                return m_ReflectionProbe;
            }
            if (m_OwnReflectionProbe == null)
            {
                var go = new GameObject("EnvLight Reflections");
                go.transform.SetParent(transform, false);
                m_OwnReflectionProbe = go.AddComponent<ReflectionProbe>();
                // The room is at infinity: one probe, no box projection, its box around everything.
                m_OwnReflectionProbe.size = new Vector3(OwnProbeSize, OwnProbeSize, OwnProbeSize);
                m_OwnReflectionProbe.importance = OwnProbeImportance;
            }
            return m_OwnReflectionProbe;
        }

        /// <summary>Edge of the manager's own probe's box (metres): every object in an AR scene is inside it.</summary>
        const float OwnProbeSize = 10000f;
        /// <summary>Importance of the manager's own probe: above the default (1) of the scene's baked probes.</summary>
        const int OwnProbeImportance = 100;

        void RestoreDrivenProbe()
        {
            if (m_DrivenProbe != null)
            {
                m_DrivenProbe.mode = m_DrivenMode;
                m_DrivenProbe.customBakedTexture = m_DrivenTexture;
                m_DrivenProbe.intensity = m_DrivenIntensity;
            }
            m_DrivenProbe = null;
        }

        /// <summary>Gives back what the reflections took: the assigned probe's state, the own probe and the cube map.</summary>
        void ReleaseReflections()
        {
            RestoreDrivenProbe();
            if (m_OwnReflectionProbe != null) { Destroy(m_OwnReflectionProbe.gameObject); m_OwnReflectionProbe = null; }
            if (m_ReflectionCubemap != null) { Destroy(m_ReflectionCubemap); m_ReflectionCubemap = null; }
            m_ReflectionBudget.Reset();
        }
    }
}
