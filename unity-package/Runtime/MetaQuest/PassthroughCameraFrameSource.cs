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
    /// Meta Quest 3 / 3S passthrough camera through MRUK's PassthroughCameraAccess: GetTexture() for
    /// the image, GetCameraPose() for the camera's pose at the image timestamp. Needs
    /// horizonos.permission.HEADSET_CAMERA in AndroidManifest.xml; asks for it once at runtime.
    /// </summary>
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

        string m_Reason = "waiting for the passthrough camera";
#if UNITY_ANDROID && !UNITY_EDITOR
        bool m_PermissionAsked;
#endif

        public PassthroughCameraAccess cameraAccess { get { return m_CameraAccess; } set { m_CameraAccess = value; } }

        public bool isAvailable
        {
            get { return m_CameraAccess != null && m_CameraAccess.enabled && m_CameraAccess.IsPlaying && HasPermission(); }
        }

        public string unavailableReason { get { return isAvailable ? null : m_Reason; } }

        void Start()
        {
#if UNITY_ANDROID && !UNITY_EDITOR
            if (!Permission.HasUserAuthorizedPermission(HeadsetCameraPermission) && !m_PermissionAsked)
            {
                m_PermissionAsked = true;
                m_Reason = "waiting for the headset camera permission (" + HeadsetCameraPermission + ")";
                var callbacks = new PermissionCallbacks();
                callbacks.PermissionDenied += p => m_Reason = "headset camera permission denied (" + HeadsetCameraPermission + ")";
                callbacks.PermissionDeniedAndDontAskAgain += p => m_Reason = "headset camera permission denied (" + HeadsetCameraPermission + ")";
                callbacks.PermissionGranted += p => m_Reason = "waiting for the passthrough camera";
                Permission.RequestUserPermission(HeadsetCameraPermission, callbacks);
            }
#endif
            if (m_CameraAccess == null) m_Reason = "PassthroughCameraFrameSource has no PassthroughCameraAccess";
        }

        static bool HasPermission()
        {
#if UNITY_ANDROID && !UNITY_EDITOR
            return Permission.HasUserAuthorizedPermission(HeadsetCameraPermission);
#else
            return true;
#endif
        }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (!isAvailable || !m_CameraAccess.IsUpdatedThisFrame) return false;
            var texture = m_CameraAccess.GetTexture();
            if (texture == null) return false;
            Pose pose = m_CameraAccess.GetCameraPose();
            var rotation = pose.rotation;
            var position = pose.position;
            if (m_TrackingSpace != null)
            {
                rotation = m_TrackingSpace.rotation * rotation;
                position = m_TrackingSpace.TransformPoint(position);
            }
            var info = new EnvLightFrameInfo
            {
                cameraRotation = rotation,
                cameraPosition = position,
                timestamp = (m_CameraAccess.Timestamp - new DateTime(1970, 1, 1, 0, 0, 0, DateTimeKind.Utc)).TotalSeconds,
                flipVertically = m_FlipVertically,
            };
            sink.SubmitTexture(texture, info);
            return true;
        }
    }
}
#endif
