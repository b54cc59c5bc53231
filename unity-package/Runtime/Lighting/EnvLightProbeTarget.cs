using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// Spatially varying lighting (Marques et al. 2021, Section 5.3): the active manager estimates on
    /// a crop of the camera frame around this renderer and writes the result as this renderer's own
    /// SH (unity_SHAr ... unity_SHC, packed as Unity packs them) through a MaterialPropertyBlock.
    /// While overriding, the renderer's lightProbeUsage is LightProbeUsage.CustomProvided, so Unity
    /// does not overwrite those constants with light probes or the ambient probe. Each target is its
    /// own native estimator stream (own world-space smoothing with this target's half-life, the
    /// manager's hysteresis thresholds, no world probe: see EnvLightManager.TargetOptions).
    /// </summary>
    [RequireComponent(typeof(Renderer))]
    [DisallowMultipleComponent]
    [AddComponentMenu("EnvLight/EnvLight Probe Target")]
    public class EnvLightProbeTarget : MonoBehaviour
    {
        [Tooltip("Minimum crop size relative to the renderer's extent in the frame (context around the object). " +
                 "Crops are at least the manager's Crop Field Of View wide.")]
        [SerializeField] float m_CropMargin = 2f;

        [Tooltip("Smoothing half-life of this renderer's SH (seconds), applied by the native estimator of this target's stream.")]
        [SerializeField] float m_HalfLifeSeconds = 0.5f;

        Renderer m_Renderer;
        MaterialPropertyBlock m_Block;
        MaterialPropertyBlock m_AuthoredBlock;
        LightProbeUsage m_AuthoredUsage;
        bool m_Overriding;
        readonly float[] m_Current = new float[27];
        internal EstimatorOptions streamOptions;      // the manager's cache of this target's estimator configuration

        public float cropMargin { get { return m_CropMargin; } set { m_CropMargin = Mathf.Max(1f, value); } }
        public float halfLifeSeconds { get { return m_HalfLifeSeconds; } set { m_HalfLifeSeconds = Mathf.Max(0f, value); } }
        public Renderer targetRenderer { get { if (m_Renderer == null) m_Renderer = GetComponent<Renderer>(); return m_Renderer; } }
        /// <summary>True while this target writes its own SH into the renderer.</summary>
        public bool isOverriding { get { return m_Overriding; } }
        /// <summary>The SH currently written to the renderer (Unity form), or null before the first estimate.</summary>
        public float[] currentUnitySh { get { return m_Overriding ? (float[])m_Current.Clone() : null; } }

        /// <summary>
        /// This target's estimator stream: a number unique in the process, never 0 (the global estimate). Not
        /// Object.GetInstanceID, which is error-obsolete from Unity 6000.5 (its EntityId replacement does not exist in 2022.3).
        /// </summary>
        internal int jobTag { get { if (m_Tag == 0) m_Tag = StreamTags.Next(); return m_Tag; } }
        int m_Tag;

        void OnEnable()
        {
            EnvLightManager.RegisterTarget(this);
        }

        void OnDisable()
        {
            EnvLightManager.UnregisterTarget(this);
            Restore();
        }

        /// <summary>
        /// Applies a world-space Unity-form SH estimate (already scaled and blended by the manager; held still
        /// by the native hysteresis of this target's stream). An unchanged estimate is not written again.
        /// </summary>
        internal void ApplyEstimate(float[] unitySh)
        {
            if (!ShPacking.IsFinite(unitySh)) return;
            if (m_Overriding && SameValues(unitySh, m_Current)) return;
            System.Array.Copy(unitySh, m_Current, 27);
            using (EnvLightProfiling.PerRenderer.Auto())
            {
                var r = targetRenderer;
                if (r == null) return;
                if (m_Block == null) m_Block = new MaterialPropertyBlock();
                if (!m_Overriding)
                {
                    m_AuthoredUsage = r.lightProbeUsage;
                    if (m_AuthoredBlock == null) m_AuthoredBlock = new MaterialPropertyBlock();
                    r.GetPropertyBlock(m_AuthoredBlock);            // whatever the app had set, given back on Restore
                    r.lightProbeUsage = LightProbeUsage.CustomProvided;
                    m_Overriding = true;
                }
                r.GetPropertyBlock(m_Block);
                UnityShConversion.SetShaderConstants(m_Block, m_Current);
                r.SetPropertyBlock(m_Block);
            }
        }

        /// <summary>Gives the renderer back to Unity's own probe lighting and the property block it had before.</summary>
        public void Restore()
        {
            if (!m_Overriding) return;
            var r = targetRenderer;
            if (r != null)
            {
                r.lightProbeUsage = m_AuthoredUsage;
                r.SetPropertyBlock(m_AuthoredBlock == null || m_AuthoredBlock.isEmpty ? null : m_AuthoredBlock);
            }
            m_Overriding = false;
        }

        static bool SameValues(float[] a, float[] b)
        {
            for (int i = 0; i < 27; i++) if (a[i] != b[i]) return false;
            return true;
        }
    }
}
