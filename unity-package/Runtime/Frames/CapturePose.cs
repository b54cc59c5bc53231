using UnityEngine;

namespace EnvLight
{
    /// <summary>
    /// The camera-to-world rotation of an image's own axes, which the manager hands to
    /// envlight_estimate (the native library rotates the estimate to world space and smooths there;
    /// no C# copy of that). Only the Unity-specific part lives here: which rotation belongs to a frame.
    /// </summary>
    public static class CapturePose
    {
        /// <summary>
        /// Camera rotation, then the source's fixed offset, then the image's clockwise rotation. Turning the
        /// image clockwise by a makes it upright, so the image's up axis is the camera's up turned clockwise
        /// by a as seen looking along +z, which in Unity's left-handed axes is a rotation of -a about +z.
        /// </summary>
        public static Quaternion ImageToWorld(Quaternion cameraToWorld, Quaternion? offset, int clockwiseDegrees)
        {
            var q = cameraToWorld;
            if (offset.HasValue) q = q * offset.Value;
            if (clockwiseDegrees % 360 != 0) q = q * Quaternion.AngleAxis(-clockwiseDegrees, Vector3.forward);
            return q;
        }

        /// <summary>Rotation of a per-object crop: the frame's rotation turned toward the crop centre (camera-space direction).</summary>
        public static Quaternion CropToWorld(Quaternion imageToWorld, Vector3 cropDirectionInCamera)
        {
            return imageToWorld * Quaternion.FromToRotation(Vector3.forward, cropDirectionInCamera);
        }
    }
}
