// Compiled only when AR Foundation 5.0+ is installed (asmdef versionDefines -> ENVLIGHT_ARFOUNDATION).
#if ENVLIGHT_ARFOUNDATION
using System;
using UnityEngine;
using UnityEngine.XR.ARFoundation;

namespace EnvLight
{
    /// <summary>
    /// EnvLight's estimate as AR Foundation's own ARLightEstimationData, for code written against
    /// AR Foundation light estimation (e.g. its HDR light estimation sample). The values follow
    /// <see cref="EnvLightLightEstimation"/>; the unit differences are listed there and in the docs.
    /// </summary>
    public static class EnvLightARFoundationExtensions
    {
        public static ARLightEstimationData ToARLightEstimationData(this EnvLightEstimate estimate)
        {
            var e = EnvLightLightEstimation.From(estimate);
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
    /// the active EnvLightManager, so an app that reads ARCameraFrameEventArgs.lightEstimation can read
    /// this instead (turn AR Foundation's own estimation off: requestedLightEstimation = None).
    /// </summary>
    [AddComponentMenu("EnvLight/AR Light Estimation Adapter")]
    public class ARLightEstimationAdapter : MonoBehaviour
    {
        [Tooltip("Empty = the active EnvLightManager.")]
        [SerializeField] EnvLightManager m_Manager;
        EnvLightManager m_Subscribed;

        public event Action<ARLightEstimationData> lightEstimationUpdated;

        /// <summary>The last converted estimate, or null.</summary>
        public ARLightEstimationData? latest { get; private set; }

        void OnEnable() { Subscribe(); }
        void OnDisable() { if (m_Subscribed != null) { m_Subscribed.estimateUpdated -= OnEstimate; m_Subscribed = null; } }
        void Update() { if (m_Subscribed == null) Subscribe(); }

        void Subscribe()
        {
            var m = m_Manager != null ? m_Manager : EnvLightManager.active;
            if (m == null || m == m_Subscribed) return;
            m.estimateUpdated += OnEstimate;
            m_Subscribed = m;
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
