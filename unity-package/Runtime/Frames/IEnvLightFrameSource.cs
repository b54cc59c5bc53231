using UnityEngine;

namespace EnvLight
{
    /// <summary>
    /// Pinhole intrinsics of a frame in viewport units: u = fu * x/z + cu, v = fv * y/z + cv, with the
    /// frame [0,1]^2, bottom-left origin, v up, camera space +x right, +y up, +z forward (the
    /// convention of Unity's and MRUK's WorldToViewportPoint). Sources that know their camera's
    /// intrinsics (Quest passthrough, AR Foundation) report them; the manager then sizes per-object
    /// crops and the classical estimator's field of view from the real camera instead of guessing.
    /// </summary>
    public struct EnvLightViewportIntrinsics
    {
        public float fu, fv, cu, cv;

        public EnvLightViewportIntrinsics(float fu, float fv, float cu, float cv) { this.fu = fu; this.fv = fv; this.cu = cu; this.cv = cv; }

        public PinholeModel ToPinhole() { return new PinholeModel(fu, fv, cu, cv); }

        /// <summary>Horizontal field of view (degrees) of the whole frame.</summary>
        public float horizontalFieldOfView { get { return ToPinhole().HorizontalFovDegrees; } }
    }

    /// <summary>Everything about a captured frame except its pixels.</summary>
    public struct EnvLightFrameInfo
    {
        /// <summary>World-space rotation of the capturing camera at capture time (null = use the manager's camera transform).</summary>
        public Quaternion? cameraRotation;
        /// <summary>World-space position of the capturing camera (for per-renderer crops; null = the manager's camera).</summary>
        public Vector3? cameraPosition;
        /// <summary>Extra rotation after the camera rotation (e.g. a webcam that faces the user); null = none.</summary>
        public Quaternion? rotationOffset;
        /// <summary>Capture time in seconds on the source's clock; drives the native smoothing, so it must increase.</summary>
        public double timestamp;
        /// <summary>Clockwise rotation (degrees, multiple of 90) that makes the image upright, e.g. WebCamTexture.videoRotationAngle.
        /// It is folded into the capture orientation, not applied to the pixels.</summary>
        public int clockwiseRotationDegrees;
        /// <summary>The pixels are mirrored left-right relative to what the camera sees (undone while downscaling).</summary>
        public bool flipHorizontally;
        /// <summary>The pixels are mirrored top-bottom (e.g. WebCamTexture.videoVerticallyMirrored; undone while downscaling).</summary>
        public bool flipVertically;
        /// <summary>The camera's intrinsics, when the source knows them (null = a centred pinhole with the manager's field of view).</summary>
        public EnvLightViewportIntrinsics? intrinsics;
        /// <summary>
        /// The frame's relative exposure, when the platform reports it (camera metadata: exposure time x gain):
        /// linear pixel value = scene radiance x exposure, in any unit that stays the same from frame to frame
        /// (only ratios matter). 0 = unknown (the default): the native world probe then estimates the ratio
        /// between frames from the parts of the room they both see, which is accurate once frames overlap.
        /// Pass a value only when it is the whole exposure (a duration without the gain is not).
        /// </summary>
        public float exposure;
    }

    /// <summary>
    /// Where a frame source delivers a frame. Main thread only: a source whose platform calls it back on
    /// another thread (XRCpuImage.ConvertAsync documents no thread) must hand the frame over to the main
    /// thread first, as ARFoundationFrameSource does.
    /// </summary>
    public interface IEnvLightFrameSink
    {
        /// <summary>The long side the sink estimates frames at: a CPU source should convert straight to it (no larger copy).</summary>
        int maxFrameSide { get; }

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
        /// calls exactly one of <paramref name="sink"/>'s methods, now or later on the main thread. An exception
        /// counts as a failed acquisition (the manager logs it once and tries again later).
        /// </summary>
        bool TryAcquireFrame(IEnvLightFrameSink sink);
    }
}
