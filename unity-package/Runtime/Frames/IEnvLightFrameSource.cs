using UnityEngine;

namespace EnvLight
{
    /// <summary>Everything about a captured frame except its pixels.</summary>
    public struct EnvLightFrameInfo
    {
        /// <summary>World-space rotation of the capturing camera at capture time (null = use the manager's camera transform).</summary>
        public Quaternion? cameraRotation;
        /// <summary>World-space position of the capturing camera (used for per-renderer crops; null = the manager's camera).</summary>
        public Vector3? cameraPosition;
        /// <summary>Capture time in seconds (any monotonic clock; drives the smoothing).</summary>
        public double timestamp;
        /// <summary>Clockwise rotation (degrees, multiple of 90) that makes the image upright, e.g. WebCamTexture.videoRotationAngle.
        /// It is folded into the capture orientation, not applied to the pixels.</summary>
        public int clockwiseRotationDegrees;
        /// <summary>Mirror the image left-right while downscaling (front cameras).</summary>
        public bool flipHorizontally;
        /// <summary>Mirror the image top-bottom while downscaling (e.g. WebCamTexture.videoVerticallyMirrored).</summary>
        public bool flipVertically;
    }

    /// <summary>Where a frame source delivers a frame. Main thread only.</summary>
    public interface IEnvLightFrameSink
    {
        /// <summary>GPU path: the manager downsamples <paramref name="texture"/> (Graphics.Blit) and reads it back asynchronously.
        /// The texture only needs to stay valid until the end of the current frame.</summary>
        void SubmitTexture(Texture texture, EnvLightFrameInfo info);

        /// <summary>CPU path: tightly packed RGBA32, sRGB. The bytes are copied before this returns.</summary>
        void SubmitPixels(Unity.Collections.NativeArray<byte> rgba, int width, int height, bool bottomLeftOrigin, EnvLightFrameInfo info);

        /// <summary>An acquisition that was started could not finish (the manager logs it once).</summary>
        void Fail(string reason);
    }

    /// <summary>
    /// The one small interface behind which every camera lives (Texture, WebCamTexture, AR Foundation,
    /// Meta Quest passthrough). Implement it on a MonoBehaviour and assign it to EnvLightManager.frameSource.
    /// </summary>
    public interface IEnvLightFrameSource
    {
        /// <summary>True once frames can be delivered (camera running, permission granted).</summary>
        bool isAvailable { get; }

        /// <summary>Why frames cannot be delivered (permission denied, no camera, ...), for a one-time log; null if available.</summary>
        string unavailableReason { get; }

        /// <summary>
        /// Starts acquiring the newest frame. Returns false when there is nothing new. When it returns true it
        /// calls exactly one of <paramref name="sink"/>'s methods, now or later on the main thread.
        /// </summary>
        bool TryAcquireFrame(IEnvLightFrameSink sink);
    }
}
