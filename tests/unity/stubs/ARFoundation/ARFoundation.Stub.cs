// COMPILE-TIME STAND-IN for AR Foundation 5.x/6.x (Unity.XR.ARFoundation + Unity.XR.ARSubsystems,
// see ../README.md): declarations only, no behaviour.
#pragma warning disable 67, 649, 169
using System;
using Unity.Collections;
using UnityEngine;

namespace UnityEngine.XR.ARSubsystems
{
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
        public long? timestampNs { get { throw new NotImplementedException(); } set { } }
    }

    public sealed class ARCameraManager : MonoBehaviour
    {
        public event Action<ARCameraFrameEventArgs> frameReceived;
        public bool permissionGranted { get { throw new NotImplementedException(); } }
        public bool TryAcquireLatestCpuImage(out UnityEngine.XR.ARSubsystems.XRCpuImage cpuImage) { throw new NotImplementedException(); }
    }
}
