// COMPILE-TIME STAND-IN for Meta MRUK v81+ PassthroughCameraAccess (assembly Meta.XR.MRUtilityKit,
// see ../README.md): declarations only, no behaviour.
using System;
using UnityEngine;

namespace Meta.XR
{
    public class PassthroughCameraAccess : MonoBehaviour
    {
        public bool IsPlaying { get { throw new NotImplementedException(); } }
        public bool IsUpdatedThisFrame { get { throw new NotImplementedException(); } }
        public DateTime Timestamp { get { throw new NotImplementedException(); } }
        public Texture GetTexture() { throw new NotImplementedException(); }
        public Pose GetCameraPose() { throw new NotImplementedException(); }
    }
}
