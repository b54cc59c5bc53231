// STAND-IN for Meta MRUK v81+ PassthroughCameraAccess (assembly meta.xr.mrutilitykit, the name of
// MRUK's runtime asmdef; see ../README.md and ../CHECKED.md). Signatures from MRUK's PassthroughCameraAccess.cs. State is set by tests through
// the StubSet* hooks (not MRUK API); GetTexture/GetCameraPose report it like MRUK (pose at Timestamp).
using System;
using UnityEngine;

namespace Meta.XR
{
    [DefaultExecutionOrder(-100)]
    public class PassthroughCameraAccess : MonoBehaviour
    {
        public struct CameraIntrinsics
        {
            public Vector2 FocalLength;
            public Vector2 PrincipalPoint;
            public Vector2Int SensorResolution;
            public Pose LensOffset;
        }

        Texture m_Texture;
        Pose m_Pose;
        int m_UpdatedFrame = -1;

        public bool IsPlaying { get; private set; }
        public bool IsUpdatedThisFrame { get { return m_UpdatedFrame == Time.frameCount; } }
        public DateTime Timestamp { get; private set; }
        public Vector2Int CurrentResolution { get; private set; }
        public CameraIntrinsics Intrinsics { get; private set; }
        public Texture GetTexture() { return m_Texture; }
        public Pose GetCameraPose() { return m_Pose; }

        bool m_Queued;
        DateTime m_QueuedTimestamp;
        Pose m_QueuedPose;

        /// <summary>TEST HOOK: a new camera image arrives in the next frame (applied in this component's Update, like MRUK's).</summary>
        public void StubQueueImage(Texture texture, DateTime timestamp, Pose pose)
        {
            m_Texture = texture; m_QueuedTimestamp = timestamp; m_QueuedPose = pose; m_Queued = true;
        }

        void Update()
        {
            if (!m_Queued) return;
            m_Queued = false;
            Timestamp = m_QueuedTimestamp; m_Pose = m_QueuedPose; m_UpdatedFrame = Time.frameCount; IsPlaying = true;
        }

        /// <summary>TEST HOOK: the camera's intrinsics and granted resolution.</summary>
        public void StubSetCamera(CameraIntrinsics intrinsics, Vector2Int currentResolution) { Intrinsics = intrinsics; CurrentResolution = currentResolution; }
    }
}
