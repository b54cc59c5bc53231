// TEST-ONLY engine emulation for the UnityEngine stand-in: object registry, the component
// lifecycle (Awake/OnEnable/Start/Update/OnDisable/OnDestroy through reflection, in
// DefaultExecutionOrder order), coroutines, time, logs, and the settings that are read-only in
// Unity (colour space, render pipeline). Package code must never use it; tests/unity/run.sh greps
// unity-package/ for "StubControl" and fails if it appears.
using System;
using System.Collections;
using System.Collections.Generic;
using System.Linq;
using System.Reflection;
using UnityEngine.Experimental.Rendering;
using UnityEngine.Rendering;

namespace UnityEngine
{
    /// <summary>
    /// TEST HOOK: the C# model of one fragment program of a stand-in shader (the stand-in cannot run HLSL).
    /// <paramref name="source"/> samples _MainTex as Unity's sampler would (hardware sRGB decode included).
    /// </summary>
    public delegate Vector4 StubFragment(Material material, int pass, StubSampler source, Vector2 uv);

    /// <summary>TEST HOOK: the texture a blit reads, sampled the way the GPU does for this colour space and format.</summary>
    public sealed class StubSampler
    {
        readonly Texture m_Texture;
        readonly bool m_Decode;
        internal StubSampler(Texture t)
        {
            m_Texture = t;
            // The sampler decodes only sRGB-format textures, and only in the Linear colour space.
            m_Decode = QualitySettings.activeColorSpace == ColorSpace.Linear && GraphicsFormatUtility.IsSRGBFormat(t.graphicsFormat);
        }
        public int width { get { return m_Texture.m_Width; } }
        public int height { get { return m_Texture.m_Height; } }

        /// <summary>The texel (x, y), clamped to the texture, as the sampler returns it.</summary>
        public Vector4 Texel(int x, int y)
        {
            x = Math.Min(width - 1, Math.Max(0, x)); y = Math.Min(height - 1, Math.Max(0, y));
            int o = (y * width + x) * 4;
            var t = m_Texture.m_Texels;
            return m_Decode
                ? new Vector4(Mathf.GammaToLinearSpace(t[o]), Mathf.GammaToLinearSpace(t[o + 1]), Mathf.GammaToLinearSpace(t[o + 2]), t[o + 3])
                : new Vector4(t[o], t[o + 1], t[o + 2], t[o + 3]);
        }

        /// <summary>tex2D at <paramref name="uv"/>: bilinear between texel centres (or the nearest texel with FilterMode.Point), clamp.</summary>
        public Vector4 Sample(Vector2 uv)
        {
            double u = uv.x * width - 0.5, v = uv.y * height - 0.5;
            if (m_Texture.filterMode == FilterMode.Point) return Texel((int)Math.Round(u), (int)Math.Round(v));
            int x0 = (int)Math.Floor(u), y0 = (int)Math.Floor(v);
            float fx = (float)(u - x0), fy = (float)(v - y0);
            var a = Texel(x0, y0); var b = Texel(x0 + 1, y0); var c = Texel(x0, y0 + 1); var d = Texel(x0 + 1, y0 + 1);
            return Lerp(Lerp(a, b, fx), Lerp(c, d, fx), fy);
        }

        static Vector4 Lerp(Vector4 a, Vector4 b, float t)
        {
            return new Vector4(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t, a.w + (b.w - a.w) * t);
        }
    }

    public static class StubControl
    {
        internal static readonly List<Object> s_Objects = new List<Object>();
        internal static double s_Time;
        internal static float s_DeltaTime;
        internal static int s_Frame;
        internal static ColorSpace s_ColorSpace = ColorSpace.Linear;
        internal static RenderPipelineAsset s_Pipeline;
        internal static bool s_SupportsReadback = true;
        internal static AmbientMode s_AmbientMode = AmbientMode.Skybox;
        internal static SphericalHarmonicsL2 s_AmbientProbe;
        internal static int s_LiveTemporaries, s_Blits;
        internal static RuntimePlatform s_Platform = RuntimePlatform.LinuxEditor;
        internal static string s_StreamingAssetsPath = "/stub/StreamingAssets";
        internal static string s_TemporaryCachePath = "/stub/cache";
        internal static WebCamDevice[] s_WebCamDevices = new WebCamDevice[0];
        internal static bool s_SupportsHalf = true;
        internal static string s_DataPath = "/stub/Data";
        internal static readonly Dictionary<string, Object> s_Resources = new Dictionary<string, Object>();
        internal static readonly HashSet<string> s_GrantedPermissions = new HashSet<string>();
        internal static int s_PermissionChecks;
        internal static readonly List<KeyValuePair<string, UnityEngine.Android.PermissionCallbacks>> s_PermissionRequests =
            new List<KeyValuePair<string, UnityEngine.Android.PermissionCallbacks>>();
        internal static readonly List<KeyValuePair<AsyncGPUReadbackRequest, Action<AsyncGPUReadbackRequest>>> s_Readbacks =
            new List<KeyValuePair<AsyncGPUReadbackRequest, Action<AsyncGPUReadbackRequest>>>();

        /// <summary>Every Debug.Log* call: (type, message).</summary>
        public static readonly List<KeyValuePair<LogType, string>> Logs = new List<KeyValuePair<LogType, string>>();
        /// <summary>Files inside the simulated app package, by URL (for jar:file://…!/assets/… requests).</summary>
        public static readonly Dictionary<string, byte[]> ArchiveFiles = new Dictionary<string, byte[]>();

        public static ColorSpace colorSpace { get { return s_ColorSpace; } set { s_ColorSpace = value; } }
        public static RenderPipelineAsset renderPipeline { get { return s_Pipeline; } set { s_Pipeline = value; } }
        public static bool supportsAsyncGPUReadback { get { return s_SupportsReadback; } set { s_SupportsReadback = value; } }
        public static string streamingAssetsPath { get { return s_StreamingAssetsPath; } set { s_StreamingAssetsPath = value; } }
        public static string temporaryCachePath { get { return s_TemporaryCachePath; } set { s_TemporaryCachePath = value; } }
        public static RuntimePlatform platform { get { return s_Platform; } set { s_Platform = value; } }
        public static WebCamDevice[] webCamDevices { get { return s_WebCamDevices; } set { s_WebCamDevices = value; } }
        public static int liveTemporaryRenderTextures { get { return s_LiveTemporaries; } }
        public static int blits { get { return s_Blits; } }
        public static int pendingReadbacks { get { return s_Readbacks.Count; } }
        public static double time { get { return s_Time; } set { s_Time = value; } }
        public static int frame { get { return s_Frame; } }
        /// <summary>SystemInfo.SupportsRenderTextureFormat(ARGBHalf) and whether such render textures can be made.</summary>
        public static bool supportsHalfRenderTextures { get { return s_SupportsHalf; } set { s_SupportsHalf = value; } }
        public static string dataPath { get { return s_DataPath; } set { s_DataPath = value; } }
        /// <summary>Objects Resources.Load finds, by path.</summary>
        public static Dictionary<string, Object> resources { get { return s_Resources; } }
        /// <summary>Android permissions the user has granted (Permission.HasUserAuthorizedPermission).</summary>
        public static HashSet<string> grantedPermissions { get { return s_GrantedPermissions; } }
        /// <summary>Calls of Permission.HasUserAuthorizedPermission (each is a JNI call on a device).</summary>
        public static int permissionChecks { get { return s_PermissionChecks; } }
        /// <summary>Permission.RequestUserPermission calls not answered yet.</summary>
        public static int pendingPermissionRequests { get { return s_PermissionRequests.Count; } }

        /// <summary>A shader named <paramref name="name"/> whose passes the stand-in runs as <paramref name="fragment"/>.</summary>
        public static Shader CreateShader(string name, StubFragment fragment, bool supported = true)
        {
            return new Shader { name = name, m_Fragment = fragment, m_Supported = supported };
        }

        /// <summary>A WebCamTexture.devices entry.</summary>
        public static WebCamDevice WebCamDevice(string name, bool frontFacing) { return new WebCamDevice { m_Name = name, m_FrontFacing = frontFacing }; }

        /// <summary>The user answers every pending permission request.</summary>
        public static void AnswerPermissionRequests(bool grant)
        {
            var pending = s_PermissionRequests.ToArray();
            s_PermissionRequests.Clear();
            foreach (var r in pending)
            {
                if (grant) s_GrantedPermissions.Add(r.Key);
                if (r.Value != null) r.Value.Raise(r.Key, grant);
            }
        }

        internal static StubSampler SamplerFor(Texture source, RenderTexture dest)
        {
            if (source == null || dest == null) throw new ArgumentNullException();
            if (source.m_Texels == null) throw new InvalidOperationException("stand-in texture without texels: give it pixels with StubControl.SetTexelsTopDown");
            var rs = source as RenderTexture;
            if (rs != null && rs.m_Released) throw new InvalidOperationException("Blit from a released temporary RenderTexture");
            return new StubSampler(source);
        }

        /// <summary>A fresh engine: no objects, default settings, time 0.</summary>
        public static void Reset()
        {
            foreach (var o in s_Objects.ToArray()) { var go = o as GameObject; if (go != null && !go.m_Destroyed) DestroyNow(go); }
            s_Objects.Clear();
            s_Time = 0; s_DeltaTime = 0; s_Frame = 0;
            s_ColorSpace = ColorSpace.Linear; s_Pipeline = null; s_SupportsReadback = true;
            s_AmbientMode = AmbientMode.Skybox; s_AmbientProbe = new SphericalHarmonicsL2();
            GraphicsSettings.lightsUseLinearIntensity = false;
            s_LiveTemporaries = 0; s_Blits = 0; s_Readbacks.Clear();
            s_Platform = RuntimePlatform.LinuxEditor;
            s_StreamingAssetsPath = "/stub/StreamingAssets"; s_TemporaryCachePath = "/stub/cache";
            s_WebCamDevices = new WebCamDevice[0];
            s_SupportsHalf = true; s_DataPath = "/stub/Data"; s_Resources.Clear();
            s_GrantedPermissions.Clear(); s_PermissionChecks = 0; s_PermissionRequests.Clear();
            Logs.Clear(); ArchiveFiles.Clear();
            Screen.orientation = ScreenOrientation.LandscapeLeft;
        }

        public static int CountLogs(LogType type, string contains)
        {
            int n = 0;
            foreach (var l in Logs) if (l.Key == type && (contains == null || l.Value.Contains(contains))) n++;
            return n;
        }

        internal static void AddLog(LogType type, object message) { lock (Logs) Logs.Add(new KeyValuePair<LogType, string>(type, message == null ? "null" : message.ToString())); }

        // ---------------------------------------------------------------- frames

        /// <summary>One frame: time advances, Start (once) then Update on every enabled behaviour in execution order, then coroutines, then LateUpdate.</summary>
        public static void Step(float dt = 1f / 60f)
        {
            s_DeltaTime = dt;
            s_Time += dt;
            s_Frame++;
            var behaviours = Behaviours();
            foreach (var b in behaviours)
            {
                if (!b.isActiveAndEnabled) continue;
                if (!b.m_Started) { b.m_Started = true; Invoke(b, "Start"); }
                if (b.isActiveAndEnabled) Invoke(b, "Update");
            }
            foreach (var b in behaviours) if (b.isActiveAndEnabled) AdvanceCoroutines(b);
            foreach (var b in behaviours) if (b.isActiveAndEnabled) Invoke(b, "LateUpdate");
        }

        /// <summary>Runs frames until <paramref name="done"/> or the wall-clock timeout (the estimator runs on a real thread).</summary>
        public static bool StepUntil(Func<bool> done, int timeoutMs = 10000, float dt = 1f / 30f, bool completeReadbacks = true)
        {
            var sw = System.Diagnostics.Stopwatch.StartNew();
            while (sw.ElapsedMilliseconds < timeoutMs)
            {
                Step(dt);
                if (completeReadbacks) CompleteReadbacks();
                if (done()) return true;
                System.Threading.Thread.Sleep(2);
            }
            return false;
        }

        /// <summary>Delivers every pending AsyncGPUReadback (as the GPU would a few frames later).</summary>
        public static int CompleteReadbacks()
        {
            var pending = s_Readbacks.ToArray();
            s_Readbacks.Clear();
            foreach (var p in pending) p.Value(p.Key);
            return pending.Length;
        }

        /// <summary>Forgets pending readbacks without calling back (a lost callback).</summary>
        public static int DropReadbacks() { int n = s_Readbacks.Count; s_Readbacks.Clear(); return n; }

        /// <summary>Completes pending readbacks with an error.</summary>
        public static int FailReadbacks()
        {
            var pending = s_Readbacks.ToArray();
            s_Readbacks.Clear();
            foreach (var p in pending) { var r = p.Key; r.m_Error = true; p.Value(r); }
            return pending.Length;
        }

        static List<MonoBehaviour> Behaviours()
        {
            var list = new List<MonoBehaviour>();
            foreach (var o in s_Objects) { var b = o as MonoBehaviour; if (b != null && !b.m_Destroyed) list.Add(b); }
            return list.OrderBy(Order).ThenBy(b => b.m_Id).ToList();
        }

        static int Order(MonoBehaviour b)
        {
            var a = (DefaultExecutionOrder)Attribute.GetCustomAttribute(b.GetType(), typeof(DefaultExecutionOrder), true);
            return a != null ? a.order : 0;
        }

        // ---------------------------------------------------------------- objects

        internal static void Register(Object o) { s_Objects.Add(o); }

        internal static T FindFirst<T>() where T : Object
        {
            foreach (var o in s_Objects)
            {
                var t = o as T;
                if (t == null || o.m_Destroyed) continue;
                var c = o as Component;
                if (c != null && (c.gameObject == null || !c.gameObject.activeInHierarchy)) continue;
                var b = o as Behaviour;
                if (b != null && !b.enabled) continue;
                return t;
            }
            return null;
        }

        /// <summary>Every live object of type T (what Object.FindObjectsByType would find, inactive ones included).</summary>
        public static T[] Objects<T>() where T : Object { return FindAll<T>(); }

        internal static T[] FindAll<T>() where T : Object
        {
            var l = new List<T>();
            foreach (var o in s_Objects) { var t = o as T; if (t != null && !o.m_Destroyed) l.Add(t); }
            return l.ToArray();
        }

        /// <summary>The Unity message <paramref name="method"/> (any visibility, declared anywhere in the hierarchy).</summary>
        public static void Invoke(Object target, string method)
        {
            for (var t = target.GetType(); t != null && t != typeof(MonoBehaviour); t = t.BaseType)
            {
                var m = t.GetMethod(method, BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic | BindingFlags.DeclaredOnly, null, Type.EmptyTypes, null);
                if (m == null) continue;
                try { m.Invoke(target, null); }
                catch (TargetInvocationException e)
                {
                    // Unity logs exceptions from messages and carries on; tests see them in Logs.
                    AddLog(LogType.Exception, e.InnerException.GetType().Name + ": " + e.InnerException.Message + "\n" + e.InnerException.StackTrace);
                }
                return;
            }
        }

        internal static Component AddComponent(GameObject go, Type type)
        {
            if (!typeof(Component).IsAssignableFrom(type)) throw new ArgumentException(type + " is not a Component");
            if (Attribute.IsDefined(type, typeof(DisallowMultipleComponent), true) && go.GetComponent(type) != null)
            {
                AddLog(LogType.Error, "Can't add component '" + type.Name + "' to " + go.name + " because such a component is already added to the game object!");
                return null;
            }
            foreach (RequireComponent r in Attribute.GetCustomAttributes(type, typeof(RequireComponent), true))
                if (r.m_Type0 != null && go.GetComponent(r.m_Type0) == null)
                    AddComponent(go, r.m_Type0.IsAbstract ? ConcreteFor(r.m_Type0) : r.m_Type0);
            var c = (Component)Activator.CreateInstance(type, true);
            c.m_GameObject = go;
            c.name = go.name;
            go.m_Components.Add(c);
            if (c is MonoBehaviour && go.activeInHierarchy)
            {
                Invoke(c, "Awake");
                var b = (Behaviour)c;
                if (b.isActiveAndEnabled) Invoke(c, "OnEnable");
            }
            return c;
        }

        static Type ConcreteFor(Type abstractType) { return abstractType == typeof(Renderer) ? typeof(MeshRenderer) : abstractType; }

        internal static List<Behaviour> Snapshot(GameObject go)
        {
            var l = new List<Behaviour>();
            Collect(go, l);
            return l.Where(b => b.isActiveAndEnabled).ToList();
        }

        static void Collect(GameObject go, List<Behaviour> into)
        {
            foreach (var c in go.m_Components) { var b = c as Behaviour; if (b != null && !b.m_Destroyed) into.Add(b); }
            foreach (var child in go.transform.m_Children) Collect(child.gameObject, into);
        }

        internal static void ActiveChanged(GameObject go, List<Behaviour> activeBefore)
        {
            foreach (var b in activeBefore) if (!b.isActiveAndEnabled && b is MonoBehaviour) Invoke(b, "OnDisable");
            foreach (var b in Snapshot(go))
                if (!activeBefore.Contains(b) && b is MonoBehaviour) Invoke(b, "OnEnable");
        }

        internal static void CollectInChildren<T>(GameObject go, List<T> into)
        {
            foreach (var c in go.m_Components) if (c is T && !c.m_Destroyed) into.Add((T)(object)c);
            foreach (var child in go.transform.m_Children) CollectInChildren(child.gameObject, into);
        }

        internal static void DestroyNow(Object obj)
        {
            if (ReferenceEquals(obj, null) || obj.m_Destroyed) return;
            var go = obj as GameObject;
            if (go != null)
            {
                foreach (var child in go.transform.m_Children.ToArray()) DestroyNow(child.gameObject);
                for (int i = go.m_Components.Count - 1; i >= 1; i--) DestroyNow(go.m_Components[i]);
                go.transform.m_Destroyed = true;
                go.m_Destroyed = true;
                return;
            }
            var c = obj as Component;
            if (c is Transform) throw new InvalidOperationException("Destroying the transform component is not permitted.");
            if (c is MonoBehaviour)
            {
                var b = (Behaviour)c;
                if (b.isActiveAndEnabled) Invoke(b, "OnDisable");
                Invoke(b, "OnDestroy");
            }
            obj.m_Destroyed = true;
            if (c != null && c.m_GameObject != null) c.m_GameObject.m_Components.Remove(c);
        }

        internal static Coroutine StartCoroutine(MonoBehaviour owner, IEnumerator routine)
        {
            var co = new Coroutine { Routine = routine, Owner = owner };
            // Unity runs a coroutine synchronously up to its first yield.
            if (Advance(co)) owner.m_Coroutines.Add(co);
            return co;
        }

        static void AdvanceCoroutines(MonoBehaviour b)
        {
            foreach (var co in b.m_Coroutines.ToArray())
                if (!co.Finished && !Advance(co)) b.m_Coroutines.Remove(co);
        }

        /// <summary>One step; true while the coroutine is not finished. Waits on AsyncOperations and nested enumerators.</summary>
        static bool Advance(Coroutine co)
        {
            var current = co.Routine.Current;
            var op = current as AsyncOperation;
            if (op != null && !op.isDone) return true;
            var nested = current as IEnumerator;
            if (nested != null && nested.MoveNext()) return true;
            if (!co.Routine.MoveNext()) { co.Finished = true; return false; }
            var inner = co.Routine.Current as IEnumerator;
            if (inner != null && !inner.MoveNext()) return Advance(co);     // an empty nested routine
            return true;
        }

        internal static GameObject CreatePrimitive(PrimitiveType type)
        {
            var go = new GameObject(type.ToString());
            go.AddComponent<MeshFilter>();
            go.AddComponent<MeshRenderer>();
            if (type == PrimitiveType.Sphere) go.AddComponent<SphereCollider>(); else go.AddComponent<BoxCollider>();
            return go;
        }

        // ---------------------------------------------------------------- textures and webcams

        /// <summary>Sets a texture's texels from an RGBA8 buffer that is TOP row first (like an image file).</summary>
        public static void SetTexelsTopDown(Texture t, byte[] rgbaTopDown, int width, int height)
        {
            t.Allocate(width, height);
            int row = width * 4;
            var bottomUp = new byte[rgbaTopDown.Length];
            for (int y = 0; y < height; y++) Buffer.BlockCopy(rgbaTopDown, y * row, bottomUp, (height - 1 - y) * row, row);
            t.SetBytes(bottomUp);
        }

        public static byte[] TexelsBottomUp(Texture t) { return t.Bytes(); }

        /// <summary>What WebCamTexture reports for the current frame.</summary>
        public static void SetWebCamFrame(WebCamTexture w, bool updatedThisFrame, int videoRotationAngle, bool verticallyMirrored)
        {
            w.didUpdateThisFrame = updatedThisFrame;
            w.videoRotationAngle = videoRotationAngle;
            w.videoVerticallyMirrored = verticallyMirrored;
        }

        public static void SetFormat(Texture t, Experimental.Rendering.GraphicsFormat format) { t.m_Format = format; }
    }
}
