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
    /// RGBA32 at reduced size (no GPU readback), with the AR camera's pose at the frame.
    /// </summary>
    [AddComponentMenu("EnvLight/AR Foundation Frame Source")]
    public class ARFoundationFrameSource : MonoBehaviour, IEnvLightFrameSource
    {
        [Tooltip("The ARCameraManager on the AR camera (XR Origin > Camera Offset > Main Camera).")]
        [SerializeField] ARCameraManager m_CameraManager;

        [Tooltip("Longest side of the converted image in pixels (the other side keeps the aspect).")]
        [SerializeField] int m_MaxSize = 256;

        [Tooltip("Clockwise rotation that makes the CPU image upright, per screen orientation. The CPU image is in the sensor's " +
                 "landscape orientation on ARCore and ARKit, so portrait needs 90.")]
        [SerializeField] bool m_RotateForScreenOrientation = true;

        bool m_NewFrame;
        double m_FrameTimestamp;
        Quaternion m_FrameRotation = Quaternion.identity;
        Vector3 m_FramePosition;
        bool m_Converting;

        public ARCameraManager cameraManager { get { return m_CameraManager; } set { m_CameraManager = value; } }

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

        void OnEnable() { if (m_CameraManager != null) m_CameraManager.frameReceived += OnFrameReceived; }
        void OnDisable() { if (m_CameraManager != null) m_CameraManager.frameReceived -= OnFrameReceived; }

        void OnFrameReceived(ARCameraFrameEventArgs args)
        {
            m_NewFrame = true;
            // The pose of the AR camera is updated for this frame before frameReceived fires.
            m_FrameRotation = m_CameraManager.transform.rotation;
            m_FramePosition = m_CameraManager.transform.position;
            m_FrameTimestamp = args.timestampNs.HasValue ? args.timestampNs.Value * 1e-9 : Time.realtimeSinceStartupAsDouble;
        }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (!m_NewFrame || m_Converting || m_CameraManager == null) return false;
            XRCpuImage image;
            if (!m_CameraManager.TryAcquireLatestCpuImage(out image)) return false;
            m_NewFrame = false;

            int w = image.width, h = image.height;
            float s = Mathf.Min(1f, (float)m_MaxSize / Mathf.Max(w, h));
            var outSize = new Vector2Int(Mathf.Max(16, Mathf.RoundToInt(w * s)), Mathf.Max(16, Mathf.RoundToInt(h * s)));
            var conversion = new XRCpuImage.ConversionParams(image, TextureFormat.RGBA32, XRCpuImage.Transformation.None);
            conversion.outputDimensions = outSize;

            var info = new EnvLightFrameInfo
            {
                cameraRotation = m_FrameRotation,
                cameraPosition = m_FramePosition,
                timestamp = m_FrameTimestamp,
                clockwiseRotationDegrees = m_RotateForScreenOrientation ? ClockwiseRotationFor(Screen.orientation) : 0,
            };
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
