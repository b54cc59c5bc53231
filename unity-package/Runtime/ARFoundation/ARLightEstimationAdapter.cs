// Compiled only when AR Foundation 5.0+ is installed (asmdef versionDefines -> ENVLIGHT_ARFOUNDATION).
#if ENVLIGHT_ARFOUNDATION
using System;
using UnityEngine;
using UnityEngine.XR.ARFoundation;

namespace EnvLight
{
    /// <summary>
    /// EnvLight's estimate as AR Foundation's own ARLightEstimationData, in AR Foundation's units, so that code
    /// written against AR Foundation light estimation lights the scene correctly with it. AR Foundation's HDR
    /// light estimation sample sets <c>light.intensity = averageMainLightBrightness; light.color = mainLightColor</c>
    /// and <c>RenderSettings.ambientProbe = ambientSphericalHarmonics</c>: here those are exactly the Light.color
    /// (sRGB) and Light.intensity that EnvLightManager writes to its own driven Light for this project's colour
    /// space and GraphicsSettings.lightsUseLinearIntensity, and the probe it writes. Lumens follow AR Foundation's
    /// UnitConversionUtility (brightness x 2000). See <see cref="EnvLightLightEstimation"/> for every field.
    /// </summary>
    public static class EnvLightARFoundationExtensions
    {
        public static ARLightEstimationData ToARLightEstimationData(this EnvLightEstimate estimate)
        {
            return Convert(EnvLightLightEstimation.From(estimate));
        }

        /// <summary>As <see cref="ToARLightEstimationData(EnvLightEstimate)"/> for an explicit light encoding (tests, other pipelines).</summary>
        public static ARLightEstimationData ToARLightEstimationData(this EnvLightEstimate estimate, LightIntensityMode mode)
        {
            return Convert(EnvLightLightEstimation.From(estimate, mode));
        }

        static ARLightEstimationData Convert(EnvLightLightEstimation e)
        {
            return new ARLightEstimationData
            {
                ambientSphericalHarmonics = e.ambientSphericalHarmonics,
                averageBrightness = e.averageBrightness,
                averageColorTemperature = e.averageColorTemperature,
                averageIntensityInLumens = e.averageIntensityInLumens,
                averageMainLightBrightness = e.averageMainLightBrightness,
                colorCorrection = e.colorCorrection,
                mainLightColor = e.mainLightColor,
                mainLightDirection = e.mainLightDirection,
                mainLightIntensityLumens = e.mainLightIntensityLumens,
            };
        }
    }

    /// <summary>
    /// Raises <see cref="lightEstimationUpdated"/> with an ARLightEstimationData for every estimate of
    /// the manager, so an app that reads ARCameraFrameEventArgs.lightEstimation can read this instead
    /// (turn AR Foundation's own estimation off: requestedLightEstimation = None). It listens to the
    /// assigned manager, or to the active one, and only while that manager is enabled: disabling it (or
    /// another manager taking over) moves the subscription.
    /// </summary>
    [AddComponentMenu("EnvLight/AR Light Estimation Adapter")]
    public class ARLightEstimationAdapter : MonoBehaviour
    {
        [Tooltip("Empty = the active EnvLightManager.")]
        [SerializeField] EnvLightManager m_Manager;
        EnvLightManager m_Subscribed;
        Action<EnvLightEstimateEventArgs> m_OnEstimate;

        public event Action<ARLightEstimationData> lightEstimationUpdated;

        /// <summary>The last converted estimate, or null.</summary>
        public ARLightEstimationData? latest { get; private set; }

        /// <summary>The manager whose estimates are converted now (null while it is disabled).</summary>
        public EnvLightManager subscribedManager { get { return m_Subscribed; } }

        /// <summary>The manager to listen to; null = the active one.</summary>
        public EnvLightManager manager { get { return m_Manager; } set { m_Manager = value; Resubscribe(); } }

        void OnEnable() { Resubscribe(); }
        void OnDisable() { Unsubscribe(); }
        void Update() { Resubscribe(); }

        /// <summary>Subscribed to the wanted manager while it drives the lighting, to nothing otherwise.</summary>
        void Resubscribe()
        {
            var wanted = m_Manager != null ? m_Manager : EnvLightManager.active;
            if (wanted != null && (!wanted.isActiveAndEnabled || !wanted.isActiveManager)) wanted = null;
            if (!isActiveAndEnabled) wanted = null;
            if (ReferenceEquals(wanted, m_Subscribed)) return;
            Unsubscribe();
            if (wanted == null) return;
            if (m_OnEstimate == null) m_OnEstimate = OnEstimate;
            wanted.estimateUpdated += m_OnEstimate;
            m_Subscribed = wanted;
        }

        void Unsubscribe()
        {
            if (!ReferenceEquals(m_Subscribed, null) && m_OnEstimate != null) m_Subscribed.estimateUpdated -= m_OnEstimate;
            m_Subscribed = null;
        }

        void OnEstimate(EnvLightEstimateEventArgs args)
        {
            var data = args.estimate.ToARLightEstimationData();
            latest = data;
            var h = lightEstimationUpdated;
            if (h != null) h(data);
        }
    }
}
#endif
