using UnityEngine;

namespace EnvLight
{
    /// <summary>Any Texture or RenderTexture as the camera image (e.g. a video, a capture card, a test image).</summary>
    [AddComponentMenu("EnvLight/Texture Frame Source")]
    public class TextureFrameSource : MonoBehaviour, IEnvLightFrameSource
    {
        [Tooltip("The camera image. A RenderTexture is read as it is when the estimate starts.")]
        [SerializeField] Texture m_Texture;

        [Tooltip("Camera whose rotation is the capture pose. Empty = the EnvLightManager's camera.")]
        [SerializeField] Transform m_CameraTransform;

        [Tooltip("The texture is mirrored left-right relative to what the camera saw.")]
        [SerializeField] bool m_FlipHorizontally;
        [Tooltip("The texture is mirrored top-bottom relative to what the camera saw.")]
        [SerializeField] bool m_FlipVertically;
        [Tooltip("Clockwise rotation (0, 90, 180, 270) that makes the image upright.")]
        [SerializeField] int m_ClockwiseRotationDegrees;

        public Texture texture { get { return m_Texture; } set { m_Texture = value; } }
        public Transform cameraTransform { get { return m_CameraTransform; } set { m_CameraTransform = value; } }
        public bool flipHorizontally { get { return m_FlipHorizontally; } set { m_FlipHorizontally = value; } }
        public bool flipVertically { get { return m_FlipVertically; } set { m_FlipVertically = value; } }
        public int clockwiseRotationDegrees { get { return m_ClockwiseRotationDegrees; } set { m_ClockwiseRotationDegrees = value; } }

        public bool isAvailable { get { return m_Texture != null; } }
        public string unavailableReason { get { return m_Texture != null ? null : "TextureFrameSource has no texture assigned"; } }

        public bool TryAcquireFrame(IEnvLightFrameSink sink)
        {
            if (m_Texture == null) return false;
            var info = new EnvLightFrameInfo
            {
                timestamp = Time.realtimeSinceStartupAsDouble,
                flipHorizontally = m_FlipHorizontally,
                flipVertically = m_FlipVertically,
                clockwiseRotationDegrees = m_ClockwiseRotationDegrees,
            };
            if (m_CameraTransform != null)
            {
                info.cameraRotation = m_CameraTransform.rotation;
                info.cameraPosition = m_CameraTransform.position;
            }
            sink.SubmitTexture(m_Texture, info);
            return true;
        }
    }
}
