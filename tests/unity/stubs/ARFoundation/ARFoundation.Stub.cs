// STAND-IN for AR Foundation 5.x/6.x's Unity.XR.ARFoundation assembly (see ../README.md and
// ../CHECKED.md). ARCameraManager has the behaviour the frame-source tests need, through TEST HOOKS
// (Stub* members, not AR Foundation): a real frameReceived event, a CPU image to acquire, and the
// conversion it was asked for, completed on the thread a test picks.
#pragma warning disable 67, 649, 169
using System;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Rendering;
using UnityEngine.XR.ARSubsystems;

namespace UnityEngine.XR.ARFoundation
{
    public struct ARCameraFrameEventArgs
    {
        public long? timestampNs { get; set; }
        public double? exposureDuration { get; set; }
        public float? exposureOffset { get; set; }
    }

    public struct ARLightEstimationData
    {
        public SphericalHarmonicsL2? ambientSphericalHarmonics { get; set; }
        public float? averageBrightness { get; set; }
        public float? averageColorTemperature { get; set; }
        public float? averageIntensityInLumens { get; set; }
        public float? averageMainLightBrightness { get; set; }
        public Color? colorCorrection { get; set; }
        public Color? mainLightColor { get; set; }
        public Vector3? mainLightDirection { get; set; }
        public float? mainLightIntensityLumens { get; set; }
    }

    [DisallowMultipleComponent]
    public sealed class ARCameraManager : MonoBehaviour, IStubCpuImageApi
    {
        public event Action<ARCameraFrameEventArgs> frameReceived;
        public bool permissionGranted { get { return true; } }

        public bool TryAcquireLatestCpuImage(out XRCpuImage cpuImage)
        {
            if (m_ImageSize.x <= 0 || m_ImageLive) { cpuImage = default(XRCpuImage); return false; }
            m_ImageLive = true;
            cpuImage = new XRCpuImage(this, m_ImageSize);
            return true;
        }

        public bool TryGetIntrinsics(out XRCameraIntrinsics cameraIntrinsics)
        {
            cameraIntrinsics = m_Intrinsics;
            return m_Intrinsics.resolution.x > 0;
        }

        // ---------------------------------------------------------------- TEST HOOKS (not AR Foundation)

        Vector2Int m_ImageSize;
        bool m_ImageLive;
        XRCameraIntrinsics m_Intrinsics;
        bool m_HasRequest;
        XRCpuImage.ConversionParams m_Request;
        Action<XRCpuImage.AsyncConversionStatus, XRCpuImage.ConversionParams, NativeArray<byte>> m_Callback;
        byte[] m_Output = new byte[0];

        /// <summary>TEST HOOK: raises frameReceived as a new camera frame would; returns the subscriber count.</summary>
        public int StubRaiseFrameReceived(ARCameraFrameEventArgs args)
        {
            var h = frameReceived;
            if (h == null) return 0;
            h(args);
            return h.GetInvocationList().Length;
        }

        /// <summary>TEST HOOK: raises frameReceived without counting (allocates nothing).</summary>
        public void StubRaiseFrame(ARCameraFrameEventArgs args) { var h = frameReceived; if (h != null) h(args); }

        /// <summary>TEST HOOK: the camera's CPU image size (0 = none) and intrinsics.</summary>
        public void StubSetCpuImage(Vector2Int size, XRCameraIntrinsics intrinsics) { m_ImageSize = size; m_Intrinsics = intrinsics; }

        /// <summary>TEST HOOK: the conversion asked for and not completed yet (its delegate included), if any.</summary>
        public bool StubPendingConversion(out XRCpuImage.ConversionParams conversion, out Delegate callback)
        {
            conversion = m_Request; callback = m_Callback;
            return m_HasRequest;
        }

        /// <summary>TEST HOOK: completes the pending conversion on the calling thread, every byte <paramref name="value"/>.</summary>
        public bool StubCompleteConversion(XRCpuImage.AsyncConversionStatus status, byte value)
        {
            if (!m_HasRequest) return false;
            m_HasRequest = false;
            var p = m_Request; var cb = m_Callback; m_Callback = null;
            int bytes = p.outputDimensions.x * p.outputDimensions.y * 4;
            if (m_Output.Length != bytes) m_Output = new byte[bytes];
            for (int i = 0; i < bytes; i++) m_Output[i] = value;
            var data = new NativeArray<byte>(m_Output, Allocator.None);
            cb(status, p, data);
            data.Dispose();                 // valid only during the callback, as AR Foundation's
            return true;
        }

        void IStubCpuImageApi.ConvertAsync(XRCpuImage.ConversionParams conversionParams, Action<XRCpuImage.AsyncConversionStatus, XRCpuImage.ConversionParams, NativeArray<byte>> onComplete)
        {
            if (m_HasRequest) throw new InvalidOperationException("stand-in: one conversion at a time");
            m_HasRequest = true; m_Request = conversionParams; m_Callback = onComplete;
        }

        void IStubCpuImageApi.DisposeImage() { m_ImageLive = false; }
    }
}
