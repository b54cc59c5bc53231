// Compiled only when AR Foundation 5.0+ is installed (asmdef versionDefines -> ENVLIGHT_ARFOUNDATION).
#if ENVLIGHT_ARFOUNDATION
using System;
using Unity.Collections;
using UnityEngine;
using UnityEngine.XR.ARFoundation;
using UnityEngine.XR.ARSubsystems;

namespace EnvLight
{
    /// <summary>
    /// AR Foundation (ARCore / ARKit) camera frames through XRCpuImage: converted asynchronously to
    /// RGBA32 at FULL resolution (no GPU readback), with the AR camera's pose and intrinsics at the
    /// frame. XRCpuImage's own downsampling picks pixels (nearest neighbour), so a lamp a few pixels
    /// wide would blink in and out; the native library box-filters the full image instead.
    /// </summary>
    [AddComponentMenu("EnvLight/AR Foundation Frame Source")]
    public class ARFoundationFrameSource : MonoBehaviour, IEnvLightFrameSource
    {
        [Tooltip("The ARCameraManager on the AR camera (XR Origin > Camera Offset > Main Camera).")]
        [SerializeField] ARCameraManager m_CameraManager;

        [Tooltip("Clockwise rotation that makes the CPU image upright, per screen orientation. The CPU image is in the sensor's " +
                 "landscape orientation on ARCore and ARKit, so portrait needs 90.")]
        [SerializeField] bool m_RotateForScreenOrientation = true;

        [Tooltip("Pass the camera's exposure duration (ARCameraFrameEventArgs.exposureDuration, ARKit) to the native world probe as the " +
                 "frame's relative exposure. Only right when the sensor gain (ISO) stays fixed: AR Foundation does not report the gain, " +
                 "and a wrong exposure is worse than none (without one the probe measures exposure ratios from overlapping frames).")]
        [SerializeField] bool m_UseExposureDuration = false;

        bool m_NewFrame;
        double m_FrameTimestamp;
        double? m_FrameExposureDuration;
        Quaternion m_FrameRotation = Quaternion.identity;
        Vector3 m_FramePosition;
        bool m_Converting;
        ARCameraManager m_Subscribed;

        /// <summary>Pass exposureDuration as the frame's exposure (see the field's tooltip and CameraExposure); default off.</summary>
        public bool useExposureDuration { get { return m_UseExposureDuration; } set { m_UseExposureDuration = value; } }

        /// <summary>The relative exposure this source passes for the latest frame (EnvLightFrameInfo.exposure; 0 = unknown).</summary>
        public float frameExposure { get { return m_UseExposureDuration ? CameraExposure.FromExposureDuration(m_FrameExposureDuration) : CameraExposure.Unknown; } }

        /// <summary>Changing it at run time moves the frameReceived subscription to the new manager.</summary>
        public ARCameraManager cameraManager
        {
            get { return m_CameraManager; }
            set
            {
                if (value == m_CameraManager) return;
                Unsubscribe();
                m_CameraManager = value;
                m_NewFrame = false;
                if (isActiveAndEnabled) Subscribe();
            }
        }

        public bool isAvailable
        {
            get { return m_CameraManager != null && m_CameraManager.isActiveAndEnabled && m_CameraManager.permissionGranted; }
        }

        public string unavailableReason
        {
            get
            {
                if (m_CameraManager == null) return "ARFoundationFrameSource has no ARCameraManager";
                if (!m_CameraManager.permissionGranted) return "camera permission denied (AR Foundation)";
                if (!m_CameraManager.isActiveAndEnabled) return "ARCameraManager is disabled";
                return null;
            }
        }

        void OnEnable() { Subscribe(); }
        void OnDisable() { Unsubscribe(); }

        void Subscribe()
        {
            if (m_CameraManager == null || m_Subscribed != null) return;
            m_CameraManager.frameReceived += OnFrameReceived;
            m_Subscribed = m_CameraManager;
        }

        void Unsubscribe()
        {
            if (m_Subscribed == null) return;
            m_Subscribed.frameReceived -= OnFrameReceived;
            m_Subscribed = null;
        }

        void OnFrameReceived(ARCameraFrameEventArgs args)
        {
            m_NewFrame = true;
            // The pose of the AR camera is updated for this frame before frameReceived fires.
            m_FrameRotation = m_CameraManager.transform.rotation;
            m_FramePosition = m_CameraManager.transform.position;
            m_FrameTimestamp = args.timestampNs.HasValue ? args.timestampNs.Value * 1e-9 : Time.realtimeSinceStartupAsDouble;
            // exposureOffset is not used: its relation to pixel values is not documented (CameraExposure).
            m_FrameExposureDuration = args.exposureDuration;
        }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (!m_NewFrame || m_Converting || m_CameraManager == null) return false;
            XRCpuImage image;
            if (!m_CameraManager.TryAcquireLatestCpuImage(out image)) return false;
            m_NewFrame = false;

            // Full resolution: no nearest-neighbour subsampling (see the class comment).
            var conversion = new XRCpuImage.ConversionParams(image, TextureFormat.RGBA32, XRCpuImage.Transformation.None);

            var info = new EnvLightFrameInfo
            {
                cameraRotation = m_FrameRotation,
                cameraPosition = m_FramePosition,
                timestamp = m_FrameTimestamp,
                exposure = frameExposure,
                clockwiseRotationDegrees = m_RotateForScreenOrientation ? ClockwiseRotationFor(Screen.orientation) : 0,
            };
            XRCameraIntrinsics k;
            if (m_CameraManager.TryGetIntrinsics(out k) && k.resolution.x > 0 && k.resolution.y > 0)
                info.intrinsics = IntrinsicsFromTopLeft(k.focalLength, k.principalPoint, k.resolution);
            m_Converting = true;
            image.ConvertAsync(conversion, (status, p, data) =>
            {
                m_Converting = false;
                if (status == XRCpuImage.AsyncConversionStatus.Ready)
                    sink.SubmitPixels(data, p.outputDimensions.x, p.outputDimensions.y, false, info);   // Transformation.None: top row first
                else
                    sink.Fail("XRCpuImage conversion " + status);
            });
            // Safe: the asynchronous conversion keeps its own copy of the image data.
            image.Dispose();
            return true;
        }

        /// <summary>XRCameraIntrinsics measure the principal point from the TOP-left in pixels; EnvLight's viewport v grows upward.</summary>
        public static EnvLightViewportIntrinsics IntrinsicsFromTopLeft(Vector2 focalLength, Vector2 principalPoint, Vector2Int resolution)
        {
            return new EnvLightViewportIntrinsics(focalLength.x / resolution.x, focalLength.y / resolution.y,
                principalPoint.x / resolution.x, 1f - principalPoint.y / resolution.y);
        }

        /// <summary>The sensor image is landscape with the device's "landscape left" orientation as upright.</summary>
        public static int ClockwiseRotationFor(ScreenOrientation orientation)
        {
            switch (orientation)
            {
                case ScreenOrientation.Portrait: return 90;
                case ScreenOrientation.LandscapeRight: return 180;
                case ScreenOrientation.PortraitUpsideDown: return 270;
                default: return 0;
            }
        }
    }
}
#endif
