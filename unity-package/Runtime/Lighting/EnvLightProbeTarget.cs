using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// Spatially varying lighting (Marques et al. 2021, Section 5.3): the manager estimates on the
    /// screen-space crop around this renderer and writes the result as this renderer's own SH
    /// (unity_SHAr ... unity_SHC, packed as Unity packs them) through a MaterialPropertyBlock.
    /// While active the renderer's lightProbeUsage is LightProbeUsage.CustomProvided, so Unity does
    /// not overwrite those constants with light probes or the ambient probe.
    /// </summary>
    [RequireComponent(typeof(Renderer))]
    [AddComponentMenu("EnvLight/EnvLight Probe Target")]
    public class EnvLightProbeTarget : MonoBehaviour
    {
        [Tooltip("Crop size relative to the renderer's screen-space bounds (context around the object).")]
        [SerializeField] float m_CropMargin = 2f;

        [Tooltip("Smoothing half-life of this renderer's SH (seconds).")]
        [SerializeField] float m_HalfLifeSeconds = 0.5f;

        Renderer m_Renderer;
        MaterialPropertyBlock m_Block;
        LightProbeUsage m_AuthoredUsage;
        bool m_Overriding;
        readonly TemporalSmoother m_Smoother = new TemporalSmoother(27, 27);
        readonly float[] m_Current = new float[27];

        public float cropMargin { get { return m_CropMargin; } set { m_CropMargin = Mathf.Max(1f, value); } }
        public Renderer targetRenderer { get { if (m_Renderer == null) m_Renderer = GetComponent<Renderer>(); return m_Renderer; } }
        /// <summary>The SH currently written to the renderer (Unity form), or null before the first estimate.</summary>
        public float[] currentUnitySh { get { return m_Overriding ? (float[])m_Current.Clone() : null; } }

        internal int tag { get { return GetInstanceID(); } }

        void OnEnable()
        {
            EnvLightManager.RegisterTarget(this);
        }

        void OnDisable()
        {
            EnvLightManager.UnregisterTarget(this);
            Restore();
        }

        /// <summary>Applies a world-space Unity-form SH estimate (already scaled and blended by the manager).</summary>
        internal void ApplyEstimate(float[] unitySh, double timestamp)
        {
            if (!ShPacking.IsFinite(unitySh)) return;
            m_Smoother.HalfLifeSeconds = m_HalfLifeSeconds;
            m_Smoother.Update(unitySh, timestamp);
            m_Smoother.CopyCurrent(m_Current);
            using (EnvLightProfiling.PerRenderer.Auto())
            {
                var r = targetRenderer;
                if (r == null) return;
                if (!m_Overriding)
                {
                    m_AuthoredUsage = r.lightProbeUsage;
                    r.lightProbeUsage = LightProbeUsage.CustomProvided;
                    m_Overriding = true;
                }
                if (m_Block == null) m_Block = new MaterialPropertyBlock();
                r.GetPropertyBlock(m_Block);
                UnityShConversion.SetShaderConstants(m_Block, m_Current);
                r.SetPropertyBlock(m_Block);
            }
        }

        /// <summary>Gives the renderer back to Unity's own probe lighting.</summary>
        public void Restore()
        {
            if (!m_Overriding) return;
            var r = targetRenderer;
            if (r != null)
            {
                r.lightProbeUsage = m_AuthoredUsage;
                r.SetPropertyBlock(null);
            }
            m_Overriding = false;
            m_Smoother.Reset();
        }
    }
}
