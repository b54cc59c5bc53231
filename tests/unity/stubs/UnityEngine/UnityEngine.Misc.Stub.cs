// UNITY ENGINE STAND-IN (see ../README.md): collections, profiling, permissions, networking, IMGUI.
#pragma warning disable 67, 649, 169
using System;
using System.Collections.Generic;
using System.IO;

namespace Unity.Collections
{
    public enum Allocator { Invalid = 0, None = 1, Temp = 2, TempJob = 3, Persistent = 4 }
    public enum NativeArrayOptions { UninitializedMemory = 0, ClearMemory = 1 }

    /// <summary>
    /// Backed by a managed array (a test's array is wrapped, not copied); Unity's version is native memory
    /// with the same API. Dispose marks the array's storage as freed, so a copy into or out of a disposed
    /// array throws, as Unity's safety checks do.
    /// </summary>
    public struct NativeArray<T> : IDisposable where T : struct
    {
        sealed class Storage { public T[] Data; }
        Storage m_Storage;
        public NativeArray(T[] array, Allocator allocator) { m_Storage = new Storage { Data = array }; }
        public NativeArray(int length, Allocator allocator, NativeArrayOptions options = NativeArrayOptions.ClearMemory) { m_Storage = new Storage { Data = new T[length] }; }
        public int Length { get { return IsCreated ? m_Storage.Data.Length : 0; } }
        public bool IsCreated { get { return m_Storage != null && m_Storage.Data != null; } }
        public T this[int index] { get { return Checked().Data[index]; } set { Checked().Data[index] = value; } }
        public static void Copy(NativeArray<T> src, T[] dst, int length) { Array.Copy(src.Checked().Data, dst, length); }
        public static void Copy(NativeArray<T> src, NativeArray<T> dst, int length) { Array.Copy(src.Checked().Data, dst.Checked().Data, length); }
        public void Dispose() { Checked().Data = null; }
        Storage Checked() { if (!IsCreated) throw new ObjectDisposedException("NativeArray", "The NativeArray has been deallocated"); return m_Storage; }
    }
}

namespace Unity.Profiling
{
    public struct ProfilerMarker
    {
        public ProfilerMarker(string name) { }
        public void Begin() { }
        public void End() { }
        public AutoScope Auto() { return new AutoScope(); }
        public struct AutoScope : IDisposable { public void Dispose() { } }
    }
}

namespace UnityEngine.Profiling
{
    public sealed class Profiler
    {
        Profiler() { }
        public static void BeginThreadProfiling(string threadGroupName, string threadName) { }
        public static void EndThreadProfiling() { }
    }
}

namespace UnityEngine.Android
{
    /// <summary>Unity 2022.3-6000.4 also declare PermissionDeniedAndDontAskAgain; the documentation advises
    /// PermissionDenied only (raised when that event has no subscriber) and the 6000.5+ reference no longer
    /// lists it, so it is not offered (CHECKED.md).</summary>
    public class PermissionCallbacks : AndroidJavaProxy
    {
        public PermissionCallbacks() : base("com.unity3d.player.IPermissionRequestCallbacks") { }
        public event Action<string> PermissionGranted;
        public event Action<string> PermissionDenied;

        internal void Raise(string permission, bool granted)
        {
            var h = granted ? PermissionGranted : PermissionDenied;
            if (h != null) h(permission);
        }
    }

    /// <summary>Granted permissions are StubControl.grantedPermissions; requests wait for StubControl.AnswerPermissionRequests.</summary>
    public struct Permission
    {
        public const string Camera = "android.permission.CAMERA";
        public static bool HasUserAuthorizedPermission(string permission)
        {
            UnityEngine.StubControl.s_PermissionChecks++;
            return UnityEngine.StubControl.s_GrantedPermissions.Contains(permission);
        }
        public static void RequestUserPermission(string permission, PermissionCallbacks callbacks)
        {
            UnityEngine.StubControl.s_PermissionRequests.Add(new KeyValuePair<string, PermissionCallbacks>(permission, callbacks));
        }
    }
}

namespace UnityEngine
{
    /// <summary>JNI is not modelled: every call throws (the package calls it only on an Android player).</summary>
    public class AndroidJavaObject : IDisposable
    {
        public AndroidJavaObject(string className, params object[] args) { throw Stub.NotUnity(); }
        internal AndroidJavaObject() { }
        public void Dispose() { }
        public ReturnType Call<ReturnType>(string methodName, params object[] args) { throw Stub.NotUnity(); }
        public FieldType Get<FieldType>(string fieldName) { throw Stub.NotUnity(); }
        public FieldType GetStatic<FieldType>(string fieldName) { throw Stub.NotUnity(); }
    }

    /// <summary>Only the constructor PermissionCallbacks needs; JNI proxies are not modelled.</summary>
    public class AndroidJavaProxy
    {
        public AndroidJavaProxy(string javaInterface) { }
    }

    public class AndroidJavaClass : AndroidJavaObject
    {
        public AndroidJavaClass(string className) { throw Stub.NotUnity(); }
    }
}

namespace UnityEngine.Networking
{
    public class DownloadHandler : IDisposable
    {
        internal byte[] m_Data;
        internal DownloadHandler() { }
        public byte[] data { get { return m_Data; } }
        public void Dispose() { }
    }

    public class UnityWebRequestAsyncOperation : AsyncOperation { }

    /// <summary>Completes at once: file paths and file:// URLs are read from disk, jar: URLs from StubControl.ArchiveFiles (an APK's contents).</summary>
    public class UnityWebRequest : IDisposable
    {
        public enum Result { InProgress = 0, Success = 1, ConnectionError = 2, ProtocolError = 3, DataProcessingError = 4 }

        readonly string m_Url;
        UnityWebRequest(string url) { m_Url = url; downloadHandler = new DownloadHandler(); }
        public static UnityWebRequest Get(string uri) { return new UnityWebRequest(uri); }
        public DownloadHandler downloadHandler { get; set; }
        public Result result { get; private set; }
        public string error { get; private set; }

        public UnityWebRequestAsyncOperation SendWebRequest()
        {
            byte[] bytes;
            string path = m_Url.StartsWith("file://", StringComparison.Ordinal) ? m_Url.Substring(7) : m_Url;
            if (StubControl.ArchiveFiles.TryGetValue(m_Url, out bytes)) { downloadHandler.m_Data = bytes; result = Result.Success; }
            else if (!m_Url.StartsWith("jar:", StringComparison.Ordinal) && File.Exists(path)) { downloadHandler.m_Data = File.ReadAllBytes(path); result = Result.Success; }
            else { result = Result.ProtocolError; error = "HTTP/1.1 404 Not Found"; }
            return new UnityWebRequestAsyncOperation { isDone = true };
        }
        public void Dispose() { }
    }
}

namespace UnityEngine
{
    // ---- IMGUI (inspector) ----
    public sealed class GUILayoutOption { internal GUILayoutOption() { } }
    public sealed class GUIStyle { }
    public class GUIUtility { }
    public class GUILayout
    {
        public static GUILayoutOption Width(float width) { throw Stub.NotUnity(); }
        public static GUILayoutOption Height(float height) { throw Stub.NotUnity(); }
        public static GUILayoutOption ExpandWidth(bool expand) { throw Stub.NotUnity(); }
    }
    public class GUILayoutUtility
    {
        public static Rect GetRect(float width, float height, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
    }
}
