// COMPILE-TIME STAND-IN for UnityEngine (see ../README.md): declarations only, no behaviour.
// Only the members unity-package/ uses, with the signatures of the Unity 2022.3 Scripting API.
#pragma warning disable 67, 649, 169
using System;
using System.Collections;

namespace UnityEngine
{
    static class Stub { public static Exception NotUnity() { return new NotImplementedException("compile-time stub, not Unity"); } }

    public enum HideFlags { None = 0, HideAndDontSave = 61 }
    public enum Space { World = 0, Self = 1 }
    public enum LogType { Error = 0, Assert = 1, Warning = 2, Log = 3, Exception = 4 }
    public enum FilterMode { Point = 0, Bilinear = 1, Trilinear = 2 }
    public enum TextureFormat { RGBA32 = 4, ARGB32 = 5 }
    public enum RenderTextureFormat { ARGB32 = 0 }
    public enum UserAuthorization { WebCam = 1, Microphone = 2 }
    public enum ScreenOrientation { Portrait = 1, PortraitUpsideDown = 2, LandscapeLeft = 3, LandscapeRight = 4, AutoRotation = 5 }
    public enum KeyCode { B = 98, Equals = 61, Minus = 45, KeypadPlus = 270, KeypadMinus = 269 }

    public class Object
    {
        public string name { get { throw Stub.NotUnity(); } set { } }
        public HideFlags hideFlags { get { throw Stub.NotUnity(); } set { } }
        public int GetInstanceID() { throw Stub.NotUnity(); }
        public static void Destroy(Object obj) { throw Stub.NotUnity(); }
        public static void DestroyImmediate(Object obj) { throw Stub.NotUnity(); }
        public static T FindObjectOfType<T>() where T : Object { throw Stub.NotUnity(); }
        public static implicit operator bool(Object exists) { throw Stub.NotUnity(); }
        public static bool operator ==(Object x, Object y) { throw Stub.NotUnity(); }
        public static bool operator !=(Object x, Object y) { throw Stub.NotUnity(); }
        public override bool Equals(object other) { throw Stub.NotUnity(); }
        public override int GetHashCode() { throw Stub.NotUnity(); }
    }

    public class YieldInstruction { }
    public class AsyncOperation : YieldInstruction { }
    public sealed class Coroutine : YieldInstruction { }

    public sealed class GameObject : Object
    {
        public GameObject(string name) { throw Stub.NotUnity(); }
        public T AddComponent<T>() where T : Component { throw Stub.NotUnity(); }
    }

    public class Component : Object
    {
        public Transform transform { get { throw Stub.NotUnity(); } }
        public GameObject gameObject { get { throw Stub.NotUnity(); } }
        public T GetComponent<T>() { throw Stub.NotUnity(); }
    }

    public class Behaviour : Component
    {
        public bool enabled { get { throw Stub.NotUnity(); } set { } }
        public bool isActiveAndEnabled { get { throw Stub.NotUnity(); } }
    }

    public class MonoBehaviour : Behaviour
    {
        public Coroutine StartCoroutine(IEnumerator routine) { throw Stub.NotUnity(); }
        public void StopAllCoroutines() { throw Stub.NotUnity(); }
    }

    public class Transform : Component, IEnumerable
    {
        public Vector3 position { get { throw Stub.NotUnity(); } set { } }
        public Quaternion rotation { get { throw Stub.NotUnity(); } set { } }
        public void Rotate(Vector3 axis, float angle, Space relativeTo) { throw Stub.NotUnity(); }
        public Vector3 TransformPoint(Vector3 position) { throw Stub.NotUnity(); }
        public IEnumerator GetEnumerator() { throw Stub.NotUnity(); }
    }

    public struct Ray
    {
        public Vector3 direction { get { throw Stub.NotUnity(); } set { } }
    }

    public sealed class Camera : Behaviour
    {
        public static Camera main { get { throw Stub.NotUnity(); } }
        public float fieldOfView { get { throw Stub.NotUnity(); } set { } }
        public float nearClipPlane { get { throw Stub.NotUnity(); } set { } }
        public Vector3 WorldToViewportPoint(Vector3 position) { throw Stub.NotUnity(); }
        public Ray ViewportPointToRay(Vector3 pos) { throw Stub.NotUnity(); }
    }

    public sealed class Light : Behaviour
    {
        public Color color { get { throw Stub.NotUnity(); } set { } }
        public float intensity { get { throw Stub.NotUnity(); } set { } }
    }

    public class Renderer : Component
    {
        public Rendering.LightProbeUsage lightProbeUsage { get { throw Stub.NotUnity(); } set { } }
        public bool isVisible { get { throw Stub.NotUnity(); } }
        public Bounds bounds { get { throw Stub.NotUnity(); } set { } }
        public void GetPropertyBlock(MaterialPropertyBlock properties) { throw Stub.NotUnity(); }
        public void SetPropertyBlock(MaterialPropertyBlock properties) { throw Stub.NotUnity(); }
    }

    public sealed class MaterialPropertyBlock
    {
        public void SetVector(int nameID, Vector4 value) { throw Stub.NotUnity(); }
    }

    public sealed class Shader : Object
    {
        public static int PropertyToID(string name) { throw Stub.NotUnity(); }
    }

    public class Texture : Object
    {
        public virtual int width { get { throw Stub.NotUnity(); } set { } }
        public virtual int height { get { throw Stub.NotUnity(); } set { } }
        public FilterMode filterMode { get { throw Stub.NotUnity(); } set { } }
    }

    public sealed class Texture2D : Texture
    {
        public Texture2D(int width, int height, TextureFormat textureFormat, bool mipChain) { throw Stub.NotUnity(); }
        public void SetPixels32(Color32[] colors) { throw Stub.NotUnity(); }
        public void Apply(bool updateMipmaps) { throw Stub.NotUnity(); }
    }

    public struct RenderTextureDescriptor
    {
        public RenderTextureDescriptor(int width, int height, RenderTextureFormat colorFormat, int depthBufferBits) { throw Stub.NotUnity(); }
        public bool sRGB { get { throw Stub.NotUnity(); } set { } }
        public bool useMipMap { get { throw Stub.NotUnity(); } set { } }
        public bool autoGenerateMips { get { throw Stub.NotUnity(); } set { } }
        public int msaaSamples { get { throw Stub.NotUnity(); } set { } }
    }

    public class RenderTexture : Texture
    {
        public static RenderTexture GetTemporary(RenderTextureDescriptor desc) { throw Stub.NotUnity(); }
        public static void ReleaseTemporary(RenderTexture temp) { throw Stub.NotUnity(); }
    }

    public struct WebCamDevice
    {
        public string name { get { throw Stub.NotUnity(); } }
        public bool isFrontFacing { get { throw Stub.NotUnity(); } }
    }

    public sealed class WebCamTexture : Texture
    {
        public WebCamTexture(string deviceName, int requestedWidth, int requestedHeight, int requestedFPS) { throw Stub.NotUnity(); }
        public static WebCamDevice[] devices { get { throw Stub.NotUnity(); } }
        public void Play() { throw Stub.NotUnity(); }
        public void Stop() { throw Stub.NotUnity(); }
        public bool isPlaying { get { throw Stub.NotUnity(); } }
        public bool didUpdateThisFrame { get { throw Stub.NotUnity(); } }
        public int videoRotationAngle { get { throw Stub.NotUnity(); } }
        public bool videoVerticallyMirrored { get { throw Stub.NotUnity(); } }
    }

    public sealed class Graphics
    {
        public static void Blit(Texture source, RenderTexture dest, Vector2 scale, Vector2 offset) { throw Stub.NotUnity(); }
    }

    public sealed class SystemInfo
    {
        public static bool supportsAsyncGPUReadback { get { throw Stub.NotUnity(); } }
    }

    public sealed class Application
    {
        public static bool isPlaying { get { throw Stub.NotUnity(); } }
        public static string streamingAssetsPath { get { throw Stub.NotUnity(); } }
        public static bool HasUserAuthorization(UserAuthorization mode) { throw Stub.NotUnity(); }
        public static AsyncOperation RequestUserAuthorization(UserAuthorization mode) { throw Stub.NotUnity(); }
    }

    public class Time
    {
        public static float realtimeSinceStartup { get { throw Stub.NotUnity(); } }
        public static double realtimeSinceStartupAsDouble { get { throw Stub.NotUnity(); } }
        public static float deltaTime { get { throw Stub.NotUnity(); } }
        public static int frameCount { get { throw Stub.NotUnity(); } }
    }

    public sealed class Screen
    {
        public static ScreenOrientation orientation { get { throw Stub.NotUnity(); } set { } }
    }

    public class Input
    {
        public static bool GetKeyDown(KeyCode key) { throw Stub.NotUnity(); }
    }

    public class Debug
    {
        public static void Log(object message, Object context) { throw Stub.NotUnity(); }
        public static void LogWarning(object message, Object context) { throw Stub.NotUnity(); }
        public static void LogError(object message, Object context) { throw Stub.NotUnity(); }
    }

    public sealed class RenderSettings : Object
    {
        public static Rendering.AmbientMode ambientMode { get { throw Stub.NotUnity(); } set { } }
        public static Rendering.SphericalHarmonicsL2 ambientProbe { get { throw Stub.NotUnity(); } set { } }
    }

    // ---- value types ----
    public struct Vector2
    {
        public float x, y;
        public Vector2(float x, float y) { this.x = x; this.y = y; }
    }

    public struct Vector2Int
    {
        public Vector2Int(int x, int y) { throw Stub.NotUnity(); }
        public int x { get { throw Stub.NotUnity(); } set { } }
        public int y { get { throw Stub.NotUnity(); } set { } }
    }

    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 zero { get { throw Stub.NotUnity(); } }
        public static Vector3 up { get { throw Stub.NotUnity(); } }
        public static Vector3 forward { get { throw Stub.NotUnity(); } }
        public Vector3 normalized { get { throw Stub.NotUnity(); } }
        public float sqrMagnitude { get { throw Stub.NotUnity(); } }
        public static Vector3 Scale(Vector3 a, Vector3 b) { throw Stub.NotUnity(); }
        public static Vector3 operator +(Vector3 a, Vector3 b) { throw Stub.NotUnity(); }
        public static Vector3 operator -(Vector3 a) { throw Stub.NotUnity(); }
        public static Vector3 operator *(Vector3 a, float d) { throw Stub.NotUnity(); }
        public static Vector3 operator /(Vector3 a, float d) { throw Stub.NotUnity(); }
        public string ToString(string format) { throw Stub.NotUnity(); }
    }

    public struct Vector4
    {
        public float x, y, z, w;
        public Vector4(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
    }

    public struct Quaternion
    {
        public float x, y, z, w;
        public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Quaternion identity { get { throw Stub.NotUnity(); } }
        public static Quaternion AngleAxis(float angle, Vector3 axis) { throw Stub.NotUnity(); }
        public static Quaternion LookRotation(Vector3 forward) { throw Stub.NotUnity(); }
        public static Quaternion Inverse(Quaternion rotation) { throw Stub.NotUnity(); }
        public static Quaternion FromToRotation(Vector3 fromDirection, Vector3 toDirection) { throw Stub.NotUnity(); }
        public static Quaternion Slerp(Quaternion a, Quaternion b, float t) { throw Stub.NotUnity(); }
        public static Quaternion Euler(Vector3 euler) { throw Stub.NotUnity(); }
        public static Quaternion operator *(Quaternion lhs, Quaternion rhs) { throw Stub.NotUnity(); }
        public static Vector3 operator *(Quaternion rotation, Vector3 point) { throw Stub.NotUnity(); }
        public static bool operator ==(Quaternion lhs, Quaternion rhs) { throw Stub.NotUnity(); }
        public static bool operator !=(Quaternion lhs, Quaternion rhs) { throw Stub.NotUnity(); }
        public override bool Equals(object other) { throw Stub.NotUnity(); }
        public override int GetHashCode() { throw Stub.NotUnity(); }
    }

    public struct Color
    {
        public float r, g, b, a;
        public Color(float r, float g, float b, float a) { this.r = r; this.g = g; this.b = b; this.a = a; }
        public static Color Lerp(Color a, Color b, float t) { throw Stub.NotUnity(); }
        public static implicit operator Color32(Color c) { throw Stub.NotUnity(); }
    }

    public struct Color32
    {
        public byte r, g, b, a;
        public Color32(byte r, byte g, byte b, byte a) { this.r = r; this.g = g; this.b = b; this.a = a; }
    }

    public struct Rect
    {
        public Rect(float x, float y, float width, float height) { throw Stub.NotUnity(); }
        public float x { get { throw Stub.NotUnity(); } set { } }
        public float y { get { throw Stub.NotUnity(); } set { } }
        public float width { get { throw Stub.NotUnity(); } set { } }
        public float height { get { throw Stub.NotUnity(); } set { } }
    }

    public struct Bounds
    {
        public Vector3 center { get { throw Stub.NotUnity(); } set { } }
        public Vector3 extents { get { throw Stub.NotUnity(); } set { } }
    }

    public struct Pose
    {
        public Vector3 position;
        public Quaternion rotation;
    }

    public struct Mathf
    {
        public const float PI = 3.14159274f;
        public static float Max(float a, float b) { throw Stub.NotUnity(); }
        public static int Max(int a, int b) { throw Stub.NotUnity(); }
        public static float Min(float a, float b) { throw Stub.NotUnity(); }
        public static int Min(int a, int b) { throw Stub.NotUnity(); }
        public static float Clamp(float value, float min, float max) { throw Stub.NotUnity(); }
        public static float Clamp01(float value) { throw Stub.NotUnity(); }
        public static float Lerp(float a, float b, float t) { throw Stub.NotUnity(); }
        public static float Sqrt(float f) { throw Stub.NotUnity(); }
        public static int RoundToInt(float f) { throw Stub.NotUnity(); }
        public static float LinearToGammaSpace(float value) { throw Stub.NotUnity(); }
    }

    // ---- IMGUI (sample) ----
    public sealed class GUILayoutOption { }
    public sealed class GUIStyle { }
    public sealed class GUISkin : Object { public GUIStyle box { get { throw Stub.NotUnity(); } set { } } }
    public class GUI { public static GUISkin skin { get { throw Stub.NotUnity(); } set { } } }
    public class GUILayout
    {
        public static void BeginArea(Rect screenRect, GUIStyle style) { throw Stub.NotUnity(); }
        public static void EndArea() { throw Stub.NotUnity(); }
        public static void Label(string text, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static GUILayoutOption Width(float width) { throw Stub.NotUnity(); }
        public static GUILayoutOption Height(float height) { throw Stub.NotUnity(); }
        public static GUILayoutOption ExpandWidth(bool expand) { throw Stub.NotUnity(); }
    }
    public class GUILayoutUtility
    {
        public static Rect GetRect(float width, float height, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
    }

    // ---- attributes ----
    [AttributeUsage(AttributeTargets.Field)] public sealed class SerializeField : Attribute { }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public class TooltipAttribute : PropertyAttribute { public TooltipAttribute(string tooltip) { } }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = true)]
    public class HeaderAttribute : PropertyAttribute { public HeaderAttribute(string header) { } }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public sealed class RangeAttribute : PropertyAttribute { public RangeAttribute(float min, float max) { } }
    public abstract class PropertyAttribute : Attribute { }
    [AttributeUsage(AttributeTargets.Class)] public sealed class AddComponentMenu : Attribute { public AddComponentMenu(string menuName) { } }
    [AttributeUsage(AttributeTargets.Class, AllowMultiple = true)] public sealed class RequireComponent : Attribute { public RequireComponent(Type requiredComponent) { } }
    [AttributeUsage(AttributeTargets.Class)] public class DefaultExecutionOrder : Attribute { public DefaultExecutionOrder(int order) { } }
}

namespace UnityEngine.Rendering
{
    public enum AmbientMode { Skybox = 0, Trilight = 1, Flat = 3, Custom = 4 }
    public enum LightProbeUsage { Off = 0, BlendProbes = 1, UseProxyVolume = 2, CustomProvided = 4 }

    public struct SphericalHarmonicsL2 : IEquatable<SphericalHarmonicsL2>
    {
        public float this[int rgb, int coefficient] { get { throw UnityEngine.Stub.NotUnity(); } set { } }
        public void Evaluate(Vector3[] directions, Color[] results) { throw UnityEngine.Stub.NotUnity(); }
        public bool Equals(SphericalHarmonicsL2 other) { throw UnityEngine.Stub.NotUnity(); }
    }

    public struct AsyncGPUReadbackRequest
    {
        public bool hasError { get { throw UnityEngine.Stub.NotUnity(); } }
        public Unity.Collections.NativeArray<T> GetData<T>(int layer = 0) where T : struct { throw UnityEngine.Stub.NotUnity(); }
    }

    public static class AsyncGPUReadback
    {
        public static AsyncGPUReadbackRequest Request(Texture src, int mipIndex, TextureFormat dstFormat, Action<AsyncGPUReadbackRequest> callback) { throw UnityEngine.Stub.NotUnity(); }
    }
}

namespace UnityEngine.Profiling
{
    public sealed class Profiler
    {
        public static void BeginThreadProfiling(string threadGroupName, string threadName) { throw UnityEngine.Stub.NotUnity(); }
        public static void EndThreadProfiling() { throw UnityEngine.Stub.NotUnity(); }
    }
}

namespace UnityEngine.Android
{
    public class PermissionCallbacks
    {
        public event Action<string> PermissionGranted;
        public event Action<string> PermissionDenied;
        public event Action<string> PermissionDeniedAndDontAskAgain;
    }

    public struct Permission
    {
        public const string Camera = "android.permission.CAMERA";
        public static bool HasUserAuthorizedPermission(string permission) { throw UnityEngine.Stub.NotUnity(); }
        public static void RequestUserPermission(string permission, PermissionCallbacks callbacks) { throw UnityEngine.Stub.NotUnity(); }
    }
}

namespace Unity.Collections
{
    public struct NativeArray<T> : IDisposable where T : struct
    {
        public int Length { get { throw UnityEngine.Stub.NotUnity(); } }
        public bool IsCreated { get { throw UnityEngine.Stub.NotUnity(); } }
        public static void Copy(NativeArray<T> src, T[] dst, int length) { throw UnityEngine.Stub.NotUnity(); }
        public void Dispose() { throw UnityEngine.Stub.NotUnity(); }
    }
}

namespace Unity.Profiling
{
    public struct ProfilerMarker
    {
        public ProfilerMarker(string name) { throw UnityEngine.Stub.NotUnity(); }
        public void Begin() { throw UnityEngine.Stub.NotUnity(); }
        public void End() { throw UnityEngine.Stub.NotUnity(); }
        public AutoScope Auto() { throw UnityEngine.Stub.NotUnity(); }
        public struct AutoScope : IDisposable { public void Dispose() { throw UnityEngine.Stub.NotUnity(); } }
    }
}
