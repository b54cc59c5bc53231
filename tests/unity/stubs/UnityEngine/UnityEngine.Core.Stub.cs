// UNITY ENGINE STAND-IN (see ../README.md, ../CHECKED.md). Declares only what Unity 2022.3, 6000.0
// and the newest 6000.x all declare, the same way, for the members unity-package/ and its tests use,
// plus the inherited members of Object/Component/Behaviour/MonoBehaviour that a package class could
// hide by accident (tag, name, enabled, transform, gameObject: CS0108 surfaces here as in Unity).
// Members error-obsolete in a supported version are [Obsolete(..., true)] here. Bodies emulate the documented engine behaviour that the lifecycle tests in
// tests/unity/stubtests need (object lifetime and fake-null, AddComponent/enable/disable callbacks,
// DisallowMultipleComponent, RequireComponent, coroutines, Update ticks); everything else throws.
// It is a model of Unity, not Unity: tests against it check the package's logic, not the engine.
#pragma warning disable 67, 649, 169, 618
using System;
using System.Collections;
using System.Collections.Generic;
using System.Reflection;

namespace UnityEngine
{
    static class Stub { public static Exception NotUnity() { return new NotImplementedException("compile-time stand-in, not Unity"); } }

    public enum HideFlags { None = 0, HideAndDontSave = 61 }
    public enum Space { World = 0, Self = 1 }
    public enum LogType { Error = 0, Assert = 1, Warning = 2, Log = 3, Exception = 4 }
    public enum UserAuthorization { WebCam = 1, Microphone = 2 }
    public enum ScreenOrientation { Portrait = 1, PortraitUpsideDown = 2, LandscapeLeft = 3, LandscapeRight = 4, AutoRotation = 5 }
    public enum KeyCode { B = 98, Equals = 61, Minus = 45, KeypadPlus = 270, KeypadMinus = 269 }
    public enum RuntimePlatform { OSXEditor = 0, WindowsEditor = 7, Android = 11, LinuxEditor = 16, IPhonePlayer = 8, LinuxPlayer = 13 }
    public enum RuntimeInitializeLoadType { AfterSceneLoad = 0, BeforeSceneLoad = 1, AfterAssembliesLoaded = 2, BeforeSplashScreen = 3, SubsystemRegistration = 4 }

    public class Object
    {
        static int s_NextId = 1;
        internal readonly int m_Id = s_NextId++;
        internal bool m_Destroyed;
        string m_Name = "";

        public Object() { StubControl.Register(this); }

        public string name { get { return m_Name; } set { m_Name = value ?? ""; } }
        public HideFlags hideFlags { get; set; }
        // Error-obsolete from Unity 6000.5 (UnityEngineObject.bindings.cs: "GetInstanceID is deprecated. Use GetEntityId
        // instead."), and GetEntityId does not exist in 2022.3: the package must use neither.
        [Obsolete("GetInstanceID is deprecated. Use GetEntityId instead. This will be removed in a future version.", true)]
        public int GetInstanceID() { return m_Id; }
        public override string ToString() { return m_Name + " (" + GetType().Name + ")"; }

        internal static bool Alive(Object o) { return !ReferenceEquals(o, null) && !o.m_Destroyed; }

        public static void Destroy(Object obj) { StubControl.DestroyNow(obj); }
        public static void DestroyImmediate(Object obj) { StubControl.DestroyNow(obj); }

        // Unity's "fake null": a destroyed object compares equal to null.
        public static implicit operator bool(Object exists) { return Alive(exists); }
        public static bool operator ==(Object x, Object y)
        {
            bool ax = Alive(x), ay = Alive(y);
            if (!ax && !ay) return true;
            return ReferenceEquals(x, y);
        }
        public static bool operator !=(Object x, Object y) { return !(x == y); }
        public override bool Equals(object other) { var o = other as Object; return o == this; }
        public override int GetHashCode() { return m_Id; }
    }

    public class ScriptableObject : Object { }

    public class YieldInstruction { }
    public class AsyncOperation : YieldInstruction
    {
        public bool isDone { get; internal set; }
        public float progress { get { return isDone ? 1f : 0f; } }
    }
    public sealed class Coroutine : YieldInstruction
    {
        internal Coroutine() { }
        internal IEnumerator Routine; internal MonoBehaviour Owner; internal bool Finished;
    }

    public sealed class GameObject : Object
    {
        internal readonly List<Component> m_Components = new List<Component>();
        internal bool m_Active = true;
        string m_Tag = "Untagged";

        public GameObject() : this("New Game Object") { }
        public GameObject(string name)
        {
            this.name = name;
            var t = new Transform();
            t.m_GameObject = this;
            m_Components.Add(t);
        }

        public Transform transform { get { return (Transform)m_Components[0]; } }
        public string tag { get { return m_Tag; } set { m_Tag = value; } }
        public bool CompareTag(string tag) { return m_Tag == tag; }
        public bool activeSelf { get { return m_Active; } }
        public bool activeInHierarchy
        {
            get
            {
                if (!m_Active || m_Destroyed) return false;
                var p = transform.parent;
                return p == null || p.gameObject.activeInHierarchy;
            }
        }

        public void SetActive(bool value)
        {
            if (value == m_Active) return;
            var before = StubControl.Snapshot(this);
            m_Active = value;
            StubControl.ActiveChanged(this, before);
        }

        public T AddComponent<T>() where T : Component { return (T)AddComponent(typeof(T)); }
        public Component AddComponent(Type componentType) { return StubControl.AddComponent(this, componentType); }
        public T GetComponent<T>() { foreach (var c in m_Components) if (c is T && Alive(c)) return (T)(object)c; return default(T); }
        public Component GetComponent(Type type) { foreach (var c in m_Components) if (type.IsInstanceOfType(c) && Alive(c)) return c; return null; }
        public T[] GetComponentsInChildren<T>() { var l = new List<T>(); StubControl.CollectInChildren(this, l); return l.ToArray(); }

        public static GameObject CreatePrimitive(PrimitiveType type) { return StubControl.CreatePrimitive(type); }
    }

    public class Component : Object
    {
        internal GameObject m_GameObject;

        public Transform transform { get { return m_GameObject != null ? m_GameObject.transform : null; } }
        public GameObject gameObject { get { return m_GameObject; } }
        /// <summary>Component.tag: a package field or property named "tag" hides it (CS0108).</summary>
        public string tag { get { return m_GameObject.tag; } set { m_GameObject.tag = value; } }
        public T GetComponent<T>() { return m_GameObject.GetComponent<T>(); }
        public T[] GetComponentsInChildren<T>() { return m_GameObject.GetComponentsInChildren<T>(); }
    }

    public class Behaviour : Component
    {
        internal bool m_Enabled = true;

        /// <summary>Setting it calls OnEnable/OnDisable when the GameObject is active, as Unity does.</summary>
        public bool enabled
        {
            get { return m_Enabled; }
            set
            {
                if (value == m_Enabled) return;
                bool wasActive = isActiveAndEnabled;
                m_Enabled = value;
                if (m_GameObject != null && m_GameObject.activeInHierarchy && wasActive != isActiveAndEnabled)
                    StubControl.Invoke(this, value ? "OnEnable" : "OnDisable");
            }
        }
        public bool isActiveAndEnabled { get { return m_Enabled && !m_Destroyed && m_GameObject != null && m_GameObject.activeInHierarchy; } }
    }

    public class MonoBehaviour : Behaviour
    {
        internal readonly List<Coroutine> m_Coroutines = new List<Coroutine>();
        internal bool m_Started;

        public Coroutine StartCoroutine(IEnumerator routine) { return StubControl.StartCoroutine(this, routine); }
        public void StopCoroutine(Coroutine routine) { if (routine != null) { routine.Finished = true; m_Coroutines.Remove(routine); } }
        public void StopAllCoroutines() { foreach (var c in m_Coroutines) c.Finished = true; m_Coroutines.Clear(); }
    }

    public class Transform : Component, IEnumerable
    {
        protected internal Transform() { }
        internal Transform m_Parent;
        internal readonly List<Transform> m_Children = new List<Transform>();
        Vector3 m_LocalPosition;
        Quaternion m_LocalRotation = new Quaternion(0, 0, 0, 1);
        Vector3 m_LocalScale = new Vector3(1, 1, 1);

        public Transform parent { get { return m_Parent; } set { SetParent(value, true); } }
        public Vector3 localPosition { get { return m_LocalPosition; } set { m_LocalPosition = value; } }
        public Quaternion localRotation { get { return m_LocalRotation; } set { m_LocalRotation = value.normalized; } }
        public Vector3 localScale { get { return m_LocalScale; } set { m_LocalScale = value; } }
        public Vector3 position
        {
            get { return m_Parent == null ? m_LocalPosition : m_Parent.TransformPoint(m_LocalPosition); }
            set { m_LocalPosition = m_Parent == null ? value : m_Parent.InverseTransformPoint(value); }
        }
        public Quaternion rotation
        {
            get { return m_Parent == null ? m_LocalRotation : m_Parent.rotation * m_LocalRotation; }
            set { m_LocalRotation = (m_Parent == null ? value : Quaternion.Inverse(m_Parent.rotation) * value).normalized; }
        }
        public Vector3 lossyScale { get { var s = m_LocalScale; return m_Parent == null ? s : Vector3.Scale(m_Parent.lossyScale, s); } }
        public Vector3 forward { get { return rotation * Vector3.forward; } }

        public void SetParent(Transform p, bool worldPositionStays)
        {
            var pos = position; var rot = rotation;
            if (m_Parent != null) m_Parent.m_Children.Remove(this);
            m_Parent = p;
            if (p != null) p.m_Children.Add(this);
            if (worldPositionStays) { position = pos; rotation = rot; }
        }
        public Vector3 TransformPoint(Vector3 p) { return position + rotation * Vector3.Scale(lossyScale, p); }
        public Vector3 InverseTransformPoint(Vector3 p)
        {
            var s = lossyScale;
            var l = Quaternion.Inverse(rotation) * (p - position);
            return new Vector3(l.x / s.x, l.y / s.y, l.z / s.z);
        }
        public void Rotate(Vector3 axis, float angle, Space relativeTo)
        {
            var q = Quaternion.AngleAxis(angle, axis);
            rotation = relativeTo == Space.World ? q * rotation : rotation * q;
        }
        public IEnumerator GetEnumerator() { return m_Children.GetEnumerator(); }
    }

    public class Debug
    {
        public static void Log(object message, Object context) { StubControl.AddLog(LogType.Log, message); }
        public static void LogWarning(object message) { StubControl.AddLog(LogType.Warning, message); }
        public static void LogWarning(object message, Object context) { StubControl.AddLog(LogType.Warning, message); }
        public static void LogError(object message, Object context) { StubControl.AddLog(LogType.Error, message); }
    }

    public class Time
    {
        public static float realtimeSinceStartup { get { return (float)StubControl.s_Time; } }
        public static double realtimeSinceStartupAsDouble { get { return StubControl.s_Time; } }
        public static float deltaTime { get { return StubControl.s_DeltaTime; } }
        public static float unscaledTime { get { return (float)StubControl.s_Time; } }
        public static int frameCount { get { return StubControl.s_Frame; } }
    }

    public class Application
    {
        public static bool isPlaying { get { return true; } }
        public static RuntimePlatform platform { get { return StubControl.s_Platform; } }
        public static string streamingAssetsPath { get { return StubControl.s_StreamingAssetsPath; } }
        public static string temporaryCachePath { get { return StubControl.s_TemporaryCachePath; } }
        public static string dataPath { get { return StubControl.s_DataPath; } }
        public static bool HasUserAuthorization(UserAuthorization mode) { return true; }
        public static AsyncOperation RequestUserAuthorization(UserAuthorization mode) { return new AsyncOperation { isDone = true }; }
    }

    public sealed class Screen
    {
        public static ScreenOrientation orientation { get; set; }
    }

    public class Input
    {
        public static bool GetKeyDown(KeyCode key) { return false; }
    }

    public sealed class Resources
    {
        public static T GetBuiltinResource<T>(string path) where T : Object { throw Stub.NotUnity(); }
        /// <summary>Finds what a test put in StubControl.resources.</summary>
        public static T Load<T>(string path) where T : Object { Object o; StubControl.s_Resources.TryGetValue(path, out o); return o as T; }
    }

    // ---- attributes ----
    [AttributeUsage(AttributeTargets.Field)] public sealed class SerializeField : Attribute { }
    public abstract class PropertyAttribute : Attribute { }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public class TooltipAttribute : PropertyAttribute { public TooltipAttribute(string tooltip) { } }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = true)]
    public class HeaderAttribute : PropertyAttribute { public HeaderAttribute(string header) { } }
    [AttributeUsage(AttributeTargets.Field, Inherited = true, AllowMultiple = false)]
    public sealed class RangeAttribute : PropertyAttribute { public RangeAttribute(float min, float max) { } }
    public sealed class AddComponentMenu : Attribute { public AddComponentMenu(string menuName) { } }
    [AttributeUsage(AttributeTargets.Class, AllowMultiple = true)] public sealed class RequireComponent : Attribute
    {
        public Type m_Type0;
        public RequireComponent(Type requiredComponent) { m_Type0 = requiredComponent; }
    }
    [AttributeUsage(AttributeTargets.Class, Inherited = false)] public sealed class DisallowMultipleComponent : Attribute { }
    [AttributeUsage(AttributeTargets.Class)] public class DefaultExecutionOrder : Attribute
    {
        public int order { get; private set; }
        public DefaultExecutionOrder(int order) { this.order = order; }
    }
    [AttributeUsage(AttributeTargets.Method, AllowMultiple = false)] public class RuntimeInitializeOnLoadMethodAttribute : Scripting.PreserveAttribute
    {
        public RuntimeInitializeOnLoadMethodAttribute() { }
        public RuntimeInitializeOnLoadMethodAttribute(RuntimeInitializeLoadType loadType) { this.loadType = loadType; }
        public RuntimeInitializeLoadType loadType { get; private set; }
    }
}

namespace UnityEngine.Scripting
{
    [AttributeUsage(AttributeTargets.Assembly | AttributeTargets.Class | AttributeTargets.Struct | AttributeTargets.Enum | AttributeTargets.Constructor | AttributeTargets.Method | AttributeTargets.Property | AttributeTargets.Field | AttributeTargets.Event | AttributeTargets.Interface | AttributeTargets.Delegate, Inherited = false)]
    public class PreserveAttribute : Attribute { }
}
