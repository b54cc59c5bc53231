using System.Collections;
using UnityEngine;
#if UNITY_ANDROID && !UNITY_EDITOR
using UnityEngine.Android;
#endif

namespace EnvLight
{
    /// <summary>
    /// A WebCamTexture (Editor webcam, phone camera without AR). Honours videoRotationAngle (folded
    /// into the capture orientation) and videoVerticallyMirrored (flipped while downscaling), and asks
    /// for the camera permission once; a denial is reported through unavailableReason.
    /// </summary>
    [AddComponentMenu("EnvLight/WebCam Frame Source")]
    public class WebCamFrameSource : MonoBehaviour, IEnvLightFrameSource
    {
        [Tooltip("Device name; empty = the first device (back-facing preferred on phones).")]
        [SerializeField] string m_DeviceName = "";
        [SerializeField] int m_RequestedWidth = 640;
        [SerializeField] int m_RequestedHeight = 480;
        [SerializeField] int m_RequestedFps = 30;

        [Tooltip("Camera whose rotation is the capture pose. Empty = the EnvLightManager's camera.")]
        [SerializeField] Transform m_CameraTransform;

        [Tooltip("The webcam looks at the user (laptop / selfie camera): the capture orientation is turned 180 degrees about up. " +
                 "That rotation alone already swaps left and right relative to the scene camera; the image is NOT mirrored as well.")]
        [SerializeField] bool m_FacesUser;

        [Tooltip("Tick only if this device delivers a mirrored (selfie-preview) image; WebCamTexture normally delivers the unmirrored sensor image.")]
        [SerializeField] bool m_ImageIsMirrored;

        [Tooltip("Extra rotation of the webcam relative to the camera transform (Euler degrees), for rigs where they differ.")]
        [SerializeField] Vector3 m_RotationOffsetEuler = Vector3.zero;

        WebCamTexture m_WebCam;
        string m_UnavailableReason = "webcam not started yet";
        bool m_Starting;

        public WebCamTexture webCamTexture { get { return m_WebCam; } }
        public bool facesUser { get { return m_FacesUser; } set { m_FacesUser = value; } }
        public bool imageIsMirrored { get { return m_ImageIsMirrored; } set { m_ImageIsMirrored = value; } }
        public Transform cameraTransform { get { return m_CameraTransform; } set { m_CameraTransform = value; } }
        public bool isAvailable { get { return m_WebCam != null && m_WebCam.isPlaying && m_WebCam.width > 16; } }
        public string unavailableReason { get { return isAvailable ? null : m_UnavailableReason; } }

        void OnEnable()
        {
            if (!m_Starting) StartCoroutine(StartCamera());
        }

        void OnDisable()
        {
            StopAllCoroutines();
            m_Starting = false;
            if (m_WebCam != null)
            {
                m_WebCam.Stop();
                Destroy(m_WebCam);
                m_WebCam = null;
            }
        }

        IEnumerator StartCamera()
        {
            m_Starting = true;
#if UNITY_ANDROID && !UNITY_EDITOR
            if (!Permission.HasUserAuthorizedPermission(Permission.Camera))
            {
                bool answered = false, granted = false;
                var callbacks = new PermissionCallbacks();
                callbacks.PermissionGranted += p => { answered = true; granted = true; };
                // PermissionDenied also covers "don't ask again": Unity raises it when PermissionDeniedAndDontAskAgain
                // has no subscriber, and its documentation advises PermissionDenied only (Android 12+).
                callbacks.PermissionDenied += p => { answered = true; };
                m_UnavailableReason = "waiting for the camera permission (android.permission.CAMERA)";
                Permission.RequestUserPermission(Permission.Camera, callbacks);
                while (!answered) yield return null;
                if (!granted)
                {
                    m_UnavailableReason = "camera permission denied (android.permission.CAMERA)";
                    m_Starting = false;
                    yield break;
                }
            }
#else
            if (!Application.HasUserAuthorization(UserAuthorization.WebCam))
            {
                m_UnavailableReason = "waiting for the webcam authorization";
                yield return Application.RequestUserAuthorization(UserAuthorization.WebCam);
                if (!Application.HasUserAuthorization(UserAuthorization.WebCam))
                {
                    m_UnavailableReason = "webcam authorization denied";
                    m_Starting = false;
                    yield break;
                }
            }
#endif
            var devices = WebCamTexture.devices;
            if (devices == null || devices.Length == 0)
            {
                m_UnavailableReason = "no webcam found";
                m_Starting = false;
                yield break;
            }
            string name = m_DeviceName;
            if (string.IsNullOrEmpty(name))
            {
                name = devices[0].name;
                foreach (var d in devices) if (!d.isFrontFacing) { name = d.name; break; }
            }
            m_WebCam = new WebCamTexture(name, m_RequestedWidth, m_RequestedHeight, m_RequestedFps);
            m_WebCam.Play();
            m_UnavailableReason = "webcam '" + name + "' starting";
            // WebCamTexture reports 16x16 until the first frame arrives.
            float deadline = Time.realtimeSinceStartup + 10f;
            while (m_WebCam != null && m_WebCam.width <= 16 && Time.realtimeSinceStartup < deadline) yield return null;
            if (m_WebCam != null && m_WebCam.width <= 16) m_UnavailableReason = "webcam '" + name + "' delivered no frame within 10 s";
            m_Starting = false;
        }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (!isAvailable || !m_WebCam.didUpdateThisFrame) return false;
            sink.SubmitTexture(m_WebCam, FrameInfo(Time.realtimeSinceStartupAsDouble, m_WebCam.videoRotationAngle, m_WebCam.videoVerticallyMirrored));
            return true;
        }

        /// <summary>
        /// The capture description of a webcam frame. A webcam facing the user looks the opposite way to the
        /// scene camera: its pose is the camera's turned 180 degrees about up, so what is on the webcam image's
        /// right is on the user's (and the scene camera's) left. That is a rotation, which the native library
        /// applies; mirroring the pixels too (the old behaviour) put a lamp on the wrong side.
        /// </summary>
        public EnvLightFrameInfo FrameInfo(double timestamp, int videoRotationAngle, bool videoVerticallyMirrored)
        {
            var info = new EnvLightFrameInfo
            {
                timestamp = timestamp,
                clockwiseRotationDegrees = videoRotationAngle,
                flipVertically = videoVerticallyMirrored,
                flipHorizontally = m_ImageIsMirrored,
            };
            Quaternion offset = Quaternion.Euler(m_RotationOffsetEuler);
            if (m_FacesUser) offset = offset * Quaternion.AngleAxis(180f, Vector3.up);
            if (offset != Quaternion.identity) info.rotationOffset = offset;
            if (m_CameraTransform != null)
            {
                info.cameraRotation = m_CameraTransform.rotation;
                info.cameraPosition = m_CameraTransform.position;
            }
            return info;
        }
    }
}
