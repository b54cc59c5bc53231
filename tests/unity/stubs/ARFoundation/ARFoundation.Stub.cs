// STAND-IN for AR Foundation 5.x/6.x (Unity.XR.ARFoundation + Unity.XR.ARSubsystems, see
// ../README.md). Signatures from the AR Foundation 5.1 API reference. ARCameraManager has just
// enough behaviour for the subscription test (a real frameReceived event, a test hook to raise it);
// the rest throws.
#pragma warning disable 67, 649, 169
using System;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Rendering;

namespace UnityEngine.XR.ARSubsystems
{
    public struct XRCameraIntrinsics
    {
        public XRCameraIntrinsics(Vector2 focalLength, Vector2 principalPoint, Vector2Int resolution) { this.focalLength = focalLength; this.principalPoint = principalPoint; this.resolution = resolution; }
        public Vector2 focalLength { get; private set; }
        /// <summary>From the top-left of the image, in pixels.</summary>
        public Vector2 principalPoint { get; private set; }
        public Vector2Int resolution { get; private set; }
    }

    public struct XRCpuImage : IDisposable
    {
        [Flags] public enum Transformation { None = 0, MirrorX = 1, MirrorY = 2 }
        public enum AsyncConversionStatus { Disposed = 0, Failed = 1, Pending = 2, Processing = 3, Ready = 4 }

        public struct ConversionParams
        {
            public ConversionParams(XRCpuImage image, TextureFormat format, Transformation transformation = Transformation.None) { throw new NotImplementedException(); }
            public Vector2Int outputDimensions { get { throw new NotImplementedException(); } set { } }
        }

        public int width { get { throw new NotImplementedException(); } }
        public int height { get { throw new NotImplementedException(); } }
        public void ConvertAsync(ConversionParams conversionParams, Action<AsyncConversionStatus, ConversionParams, NativeArray<byte>> onComplete) { throw new NotImplementedException(); }
        public void Dispose() { throw new NotImplementedException(); }
    }
}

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

    public sealed class ARCameraManager : MonoBehaviour
    {
        public event Action<ARCameraFrameEventArgs> frameReceived;
        public bool permissionGranted { get { return true; } }
        public bool TryAcquireLatestCpuImage(out UnityEngine.XR.ARSubsystems.XRCpuImage cpuImage) { throw new NotImplementedException(); }
        public bool TryGetIntrinsics(out UnityEngine.XR.ARSubsystems.XRCameraIntrinsics cameraIntrinsics) { throw new NotImplementedException(); }

        /// <summary>TEST HOOK (not AR Foundation): raises frameReceived as a new camera frame would; returns the subscriber count.</summary>
        public int StubRaiseFrameReceived(ARCameraFrameEventArgs args)
        {
            var h = frameReceived;
            if (h == null) return 0;
            h(args);
            return h.GetInvocationList().Length;
        }
    }
}
