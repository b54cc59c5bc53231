// Compiled only when Meta MRUK v81+ is installed (asmdef versionDefines -> ENVLIGHT_MRUK).
#if ENVLIGHT_MRUK
using System;
using Meta.XR;
using UnityEngine;
#if UNITY_ANDROID && !UNITY_EDITOR
using UnityEngine.Android;
#endif

namespace EnvLight
{
    /// <summary>
    /// Meta Quest 3 / 3S passthrough camera through MRUK's PassthroughCameraAccess. Two MRUK facts
    /// shape it:
    /// * GetTexture() is updated on the render thread before the frame is displayed, so a
    ///   Graphics.Blit issued during Update reads the PREVIOUS camera image, while Timestamp and
    ///   GetCameraPose() already describe the newest one. The source records (frame, timestamp, pose)
    ///   of every new image and hands the manager the entry of the image the blit will actually read.
    /// * The camera has its own pose and intrinsics (FocalLength, PrincipalPoint in sensor pixels,
    ///   bottom-left origin, and a centred crop of the sensor for CurrentResolution); they are passed
    ///   on so per-object crops and the field of view come from this camera, not the scene camera.
    /// Needs horizonos.permission.HEADSET_CAMERA in AndroidManifest.xml; asks for it once at runtime.
    /// The permission is checked once (Start) and then followed through the request's callbacks: no JNI
    /// call per frame. Frames need no check of their own: MRUK's PassthroughCameraAccess only plays
    /// (IsPlaying) once the permission is granted.
    /// </summary>
    [DefaultExecutionOrder(-60)]     // after PassthroughCameraAccess (-100) updates, before EnvLightManager (-50) acquires
    [AddComponentMenu("EnvLight/Passthrough Camera Frame Source (Meta Quest)")]
    public class PassthroughCameraFrameSource : MonoBehaviour, IEnvLightFrameSource
    {
        public const string HeadsetCameraPermission = "horizonos.permission.HEADSET_CAMERA";

        [Tooltip("MRUK's PassthroughCameraAccess component (Left or Right camera).")]
        [SerializeField] PassthroughCameraAccess m_CameraAccess;

        [Tooltip("GetCameraPose() is in tracking space; set the rig's tracking-space transform (e.g. OVRCameraRig/TrackingSpace) if the rig is moved or rotated in the scene.")]
        [SerializeField] Transform m_TrackingSpace;

        [Tooltip("Mirror top-bottom while downscaling, if the camera texture's rows arrive upside down on your OS/MRUK version.")]
        [SerializeField] bool m_FlipVertically;

        [Tooltip("MRUK documents that a blit reads the previous camera image; untick only if a future MRUK version changes that.")]
        [SerializeField] bool m_TextureLagsOneFrame = true;

        readonly LaggedFramePairing m_Pairing = new LaggedFramePairing();
        string m_Reason = "waiting for the passthrough camera";

        public PassthroughCameraAccess cameraAccess { get { return m_CameraAccess; } set { m_CameraAccess = value; m_Pairing.Reset(); } }

        public bool isAvailable
        {
            get { return m_CameraAccess != null && m_CameraAccess.enabled && m_CameraAccess.IsPlaying; }
        }

        public string unavailableReason { get { return isAvailable ? null : m_Reason; } }

        void Start()
        {
#if UNITY_ANDROID && !UNITY_EDITOR
            // The one permission check (a JNI call); afterwards the request's callbacks tell the state.
            if (!Permission.HasUserAuthorizedPermission(HeadsetCameraPermission))
            {
                m_Reason = "waiting for the headset camera permission (" + HeadsetCameraPermission + ")";
                var callbacks = new PermissionCallbacks();
                // PermissionDenied also covers "don't ask again": Unity raises it when PermissionDeniedAndDontAskAgain
                // has no subscriber, and its documentation advises PermissionDenied only (Android 12+).
                callbacks.PermissionDenied += OnPermissionDenied;
                callbacks.PermissionGranted += OnPermissionGranted;
                Permission.RequestUserPermission(HeadsetCameraPermission, callbacks);
            }
#endif
            if (m_CameraAccess == null) m_Reason = "PassthroughCameraFrameSource has no PassthroughCameraAccess";
        }

        void OnPermissionDenied(string permission)
        {
            m_Reason = "headset camera permission denied (" + HeadsetCameraPermission + ")";
        }

        void OnPermissionGranted(string permission)
        {
            m_Reason = "waiting for the passthrough camera";
        }

        void OnDisable() { m_Pairing.Reset(); }

        // Every frame: remember the metadata of each new image, so the blit can be paired with its own pose.
        void Update()
        {
            if (!isAvailable || !m_CameraAccess.IsUpdatedThisFrame) return;
            Pose pose = m_CameraAccess.GetCameraPose();     // the camera's pose at Timestamp (the newest image)
            var rotation = pose.rotation;
            var position = pose.position;
            if (m_TrackingSpace != null)
            {
                rotation = m_TrackingSpace.rotation * rotation;
                position = m_TrackingSpace.TransformPoint(position);
            }
            m_Pairing.Record(new TimedPose
            {
                Frame = Time.frameCount,
                Timestamp = (m_CameraAccess.Timestamp - new DateTime(1970, 1, 1, 0, 0, 0, DateTimeKind.Utc)).TotalSeconds,
                Px = position.x, Py = position.y, Pz = position.z,
                Qx = rotation.x, Qy = rotation.y, Qz = rotation.z, Qw = rotation.w,
            });
        }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (!isAvailable) return false;
            TimedPose p;
            // With the lag, the image a blit reads now is the newest one recorded in an earlier frame.
            if (!m_Pairing.TryGetImageForBlit(m_TextureLagsOneFrame ? Time.frameCount : Time.frameCount + 1, out p)) return false;
            var texture = m_CameraAccess.GetTexture();
            if (texture == null) return false;
            m_Pairing.MarkSubmitted(p.Timestamp);
            var info = new EnvLightFrameInfo
            {
                cameraRotation = new Quaternion(p.Qx, p.Qy, p.Qz, p.Qw),
                cameraPosition = new Vector3(p.Px, p.Py, p.Pz),
                timestamp = p.Timestamp,
                flipVertically = m_FlipVertically,
            };
            var k = m_CameraAccess.Intrinsics;
            var res = m_CameraAccess.CurrentResolution;
            if (k.SensorResolution.x > 0 && k.SensorResolution.y > 0 && res.x > 0 && res.y > 0)
                info.intrinsics = ViewportIntrinsics(k.FocalLength, k.PrincipalPoint, k.SensorResolution, res);
            sink.SubmitTexture(texture, info);
            return true;
        }

        /// <summary>
        /// MRUK's WorldToViewportPoint in viewport-intrinsics form: the image is the centred crop of the sensor
        /// with CurrentResolution's aspect (MRUK's CalcSensorCropRegion), principal point from the bottom-left.
        /// </summary>
        public static EnvLightViewportIntrinsics ViewportIntrinsics(Vector2 focalLength, Vector2 principalPoint, Vector2Int sensorResolution, Vector2Int currentResolution)
        {
            float sx = (float)currentResolution.x / sensorResolution.x, sy = (float)currentResolution.y / sensorResolution.y;
            float m = Mathf.Max(sx, sy);
            sx /= m; sy /= m;
            float cropW = sensorResolution.x * sx, cropH = sensorResolution.y * sy;
            float cropX = sensorResolution.x * (1f - sx) * 0.5f, cropY = sensorResolution.y * (1f - sy) * 0.5f;
            return new EnvLightViewportIntrinsics(focalLength.x / cropW, focalLength.y / cropH, (principalPoint.x - cropX) / cropW, (principalPoint.y - cropY) / cropH);
        }
    }
}
#endif
