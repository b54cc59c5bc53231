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
    /// AR Foundation (ARCore / ARKit) camera frames through XRCpuImage, with the AR camera's pose and
    /// intrinsics at the frame. The image is converted asynchronously to RGBA32 straight at the size the
    /// manager estimates at (ConversionParams.outputDimensions = the sink's maxFrameSide, aspect kept): no
    /// full-resolution copy (1920x1440 RGBA is 11 MB on ARKit). XRCpuImage downsamples by nearest neighbour,
    /// which picks pixels: a lamp a few pixels wide is caught in some frames and missed in others, an
    /// unbiased but noisy sample that the native world probe and smoothing average over frames.
    ///
    /// Threads: XRCpuImage.ConvertAsync does not document the thread of its callback, and its NativeArray
    /// is valid only during the call; the callback copies the pixels into this source's buffer under a
    /// lock, and this component's Update hands them to the (main-thread-only) sink. The callback delegate
    /// is created once: nothing is allocated per frame.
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

        enum Conversion { Idle, Converting, Ready, Failed }

        bool m_NewFrame;
        double m_FrameTimestamp;
        double? m_FrameExposureDuration;
        Quaternion m_FrameRotation = Quaternion.identity;
        Vector3 m_FramePosition;
        ARCameraManager m_Subscribed;

        // The conversion in flight (one at a time). m_State and m_Pixels are shared with the callback's thread under m_Lock.
        readonly object m_Lock = new object();
        Action<XRCpuImage.AsyncConversionStatus, XRCpuImage.ConversionParams, NativeArray<byte>> m_OnConverted;
        Conversion m_State;
        bool m_Abandoned;
        XRCpuImage.AsyncConversionStatus m_FailedStatus;
        NativeArray<byte> m_Pixels;
        int m_Width, m_Height;
        IEnvLightFrameSink m_Sink;
        EnvLightFrameInfo m_Info;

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

        void OnDisable()
        {
            Unsubscribe();
            IEnvLightFrameSink abandoned = null;
            lock (m_Lock)
            {
                if (m_State == Conversion.Converting) { m_Abandoned = true; abandoned = m_Sink; }   // its callback still comes; it is dropped
                else if (m_State != Conversion.Idle) { m_State = Conversion.Idle; abandoned = m_Sink; }
                m_Sink = null;
            }
            if (abandoned != null) abandoned.Fail("the AR Foundation frame source was disabled during a conversion");
        }

        void OnDestroy()
        {
            lock (m_Lock) { if (m_Pixels.IsCreated) m_Pixels.Dispose(); }
        }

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
            if (!m_NewFrame || m_CameraManager == null || sink == null) return false;
            lock (m_Lock) { if (m_State != Conversion.Idle) return false; }
            XRCpuImage image;
            if (!m_CameraManager.TryAcquireLatestCpuImage(out image)) return false;
            m_NewFrame = false;
            try
            {
                // Straight to the estimation size: XRCpuImage converts and downsamples in one step.
                var size = DownscalePlan.ReadbackSize(image.width, image.height, sink.maxFrameSide);
                var conversion = new XRCpuImage.ConversionParams(image, TextureFormat.RGBA32, XRCpuImage.Transformation.None);
                conversion.outputDimensions = new Vector2Int(Mathf.Min(size.Width, image.width), Mathf.Min(size.Height, image.height));
                int bytes = conversion.outputDimensions.x * conversion.outputDimensions.y * 4;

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

                if (m_OnConverted == null) m_OnConverted = OnConverted;   // one delegate for the life of the component
                lock (m_Lock)
                {
                    if (!m_Pixels.IsCreated || m_Pixels.Length < bytes)
                    {
                        if (m_Pixels.IsCreated) m_Pixels.Dispose();
                        m_Pixels = new NativeArray<byte>(bytes, Allocator.Persistent);
                    }
                    m_Sink = sink; m_Info = info; m_Abandoned = false;
                    m_State = Conversion.Converting;
                }
                try { image.ConvertAsync(conversion, m_OnConverted); }
                catch { lock (m_Lock) { m_State = Conversion.Idle; m_Sink = null; } throw; }
            }
            finally
            {
                // Safe: the asynchronous conversion keeps its own copy of the image data.
                image.Dispose();
            }
            return true;
        }

        /// <summary>XRCpuImage's completion callback, on whatever thread AR Foundation calls it: copy, never touch Unity objects.</summary>
        void OnConverted(XRCpuImage.AsyncConversionStatus status, XRCpuImage.ConversionParams conversion, NativeArray<byte> data)
        {
            lock (m_Lock)
            {
                if (m_State != Conversion.Converting) return;
                if (m_Abandoned) { m_State = Conversion.Idle; m_Abandoned = false; return; }
                int w = conversion.outputDimensions.x, h = conversion.outputDimensions.y, bytes = w * h * 4;
                if (status == XRCpuImage.AsyncConversionStatus.Ready && data.IsCreated && data.Length >= bytes && m_Pixels.IsCreated && m_Pixels.Length >= bytes)
                {
                    NativeArray<byte>.Copy(data, m_Pixels, bytes);   // the callback's array is valid only during this call
                    m_Width = w; m_Height = h;
                    m_State = Conversion.Ready;
                }
                else
                {
                    m_FailedStatus = status;
                    m_State = Conversion.Failed;
                }
            }
        }

        // Main thread: hand a finished conversion to the sink.
        void Update()
        {
            Conversion state;
            lock (m_Lock) state = m_State;
            if (state != Conversion.Ready && state != Conversion.Failed) return;
            // No conversion can start or complete while the state is Ready/Failed, so the buffer is stable here.
            var sink = m_Sink;
            m_Sink = null;
            try
            {
                if (sink == null) return;
                if (state == Conversion.Ready) sink.SubmitPixels(m_Pixels, m_Width, m_Height, false, m_Info);   // Transformation.None: top row first
                else sink.Fail("XRCpuImage conversion " + m_FailedStatus);
            }
            finally
            {
                lock (m_Lock) m_State = Conversion.Idle;
            }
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
