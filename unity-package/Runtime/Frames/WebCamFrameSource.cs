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

        [Tooltip("The webcam looks at the user (laptop / selfie camera): the capture orientation is turned 180 degrees about up and the image mirrored.")]
        [SerializeField] bool m_FacesUser;

        [Tooltip("Extra rotation of the webcam relative to the camera transform (Euler degrees), for rigs where they differ.")]
        [SerializeField] Vector3 m_RotationOffsetEuler = Vector3.zero;

        WebCamTexture m_WebCam;
        string m_UnavailableReason = "webcam not started yet";
        bool m_Starting;

        public WebCamTexture webCamTexture { get { return m_WebCam; } }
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
                callbacks.PermissionDenied += p => { answered = true; };
                callbacks.PermissionDeniedAndDontAskAgain += p => { answered = true; };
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
            var info = new EnvLightFrameInfo
            {
                timestamp = Time.realtimeSinceStartupAsDouble,
                clockwiseRotationDegrees = m_WebCam.videoRotationAngle,
                flipVertically = m_WebCam.videoVerticallyMirrored,
                flipHorizontally = m_FacesUser,
            };
            Quaternion offset = Quaternion.Euler(m_RotationOffsetEuler);
            if (m_FacesUser) offset = offset * Quaternion.AngleAxis(180f, Vector3.up);
            if (m_CameraTransform != null)
            {
                info.cameraRotation = m_CameraTransform.rotation * offset;
                info.cameraPosition = m_CameraTransform.position;
            }
            else if (offset != Quaternion.identity)
            {
                var cam = Camera.main;
                if (cam != null) info.cameraRotation = cam.transform.rotation * offset;
            }
            sink.SubmitTexture(m_WebCam, info);
            return true;
        }
    }
}
