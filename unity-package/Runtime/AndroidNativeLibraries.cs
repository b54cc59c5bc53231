using System;
using UnityEngine;

namespace EnvLight
{
    /// <summary>
    /// The app's native library directory (ApplicationInfo.nativeLibraryDir), asked once per process through
    /// JNI on an Android player; null everywhere else (the manager then derives it from the APK path, see
    /// <see cref="OnnxRuntimeLocation.NativeLibraryDirFromApk"/>).
    /// </summary>
    internal static class AndroidNativeLibraries
    {
        static bool s_Queried;
        static string s_Dir;

        internal static string NativeLibraryDir()
        {
            if (s_Queried) return s_Dir;
            s_Queried = true;
#if UNITY_ANDROID && !UNITY_EDITOR
            try
            {
                using (var player = new AndroidJavaClass("com.unity3d.player.UnityPlayer"))
                using (var activity = player.GetStatic<AndroidJavaObject>("currentActivity"))
                using (var info = activity.Call<AndroidJavaObject>("getApplicationInfo"))
                    s_Dir = info.Get<string>("nativeLibraryDir");
            }
            catch (Exception e)
            {
                Debug.LogWarning("EnvLight: could not read ApplicationInfo.nativeLibraryDir (" + e.Message + "); deriving it from the APK path.");
                s_Dir = null;
            }
#endif
            return s_Dir;
        }
    }
}
