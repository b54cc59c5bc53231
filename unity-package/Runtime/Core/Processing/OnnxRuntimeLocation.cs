// Where ONNX Runtime is on Android, as an absolute path for envlight_config.runtime_path. Pure C#
// (tested under mono); EnvLightManager asks AndroidNativeLibraries for the directory.
//
// The native library's own default, "next to envlight's library", finds the file that holds
// envlight's code from /proc/self/maps. When Android maps native libraries straight from the APK
// (android:extractNativeLibs="false", the default of recent Gradle plugins), that file is base.apk
// and the search finds nothing, so the CNN silently became the classical fallback. The app's native
// library directory (ApplicationInfo.nativeLibraryDir) is where Android extracts the APK's
// lib/<abi>/ files; it is the path we hand over. When the libraries are not extracted the file is
// not there either: that is said at once, with the fix, and the estimate carries the fallback flag.
using System;

namespace EnvLight
{
    public static class OnnxRuntimeLocation
    {
        /// <summary>The ONNX Runtime library file name on Android (the one in Runtime/Plugins/Android/arm64-v8a).</summary>
        public const string AndroidLibraryName = "libonnxruntime.so";

        /// <summary>
        /// <paramref name="nativeLibraryDir"/>/libonnxruntime.so, or null when the directory is unknown or not absolute
        /// (the native library refuses relative paths; nothing is ever resolved against the working directory).
        /// </summary>
        public static string AndroidRuntimePath(string nativeLibraryDir)
        {
            if (string.IsNullOrEmpty(nativeLibraryDir) || nativeLibraryDir[0] != '/') return null;
            return nativeLibraryDir.TrimEnd('/') + "/" + AndroidLibraryName;
        }

        /// <summary>
        /// ApplicationInfo.nativeLibraryDir as Android lays it out for an installed app, from the path of its
        /// base APK (Application.dataPath, e.g. /data/app/~~x/com.example-y/base.apk): &lt;APK folder&gt;/lib/arm64.
        /// Used only when the JNI query gives nothing. Null when <paramref name="apkPath"/> is not an absolute .apk path.
        /// </summary>
        public static string NativeLibraryDirFromApk(string apkPath)
        {
            if (string.IsNullOrEmpty(apkPath) || apkPath[0] != '/' || !apkPath.EndsWith(".apk", StringComparison.Ordinal)) return null;
            int slash = apkPath.LastIndexOf('/');
            return (slash <= 0 ? "" : apkPath.Substring(0, slash)) + "/lib/arm64";
        }

        /// <summary>Why the CNN cannot run with <paramref name="runtimePath"/>, or null when the file is there.</summary>
        public static string AndroidMissingRuntimeHint(string runtimePath, bool fileExists)
        {
            if (runtimePath == null)
                return "the app's native library directory is unknown, so ONNX Runtime cannot be located; the classical estimator will run.";
            if (fileExists) return null;
            return "ONNX Runtime is not at " + runtimePath + ": the app's native libraries are not extracted from the APK. "
                + "Set android:extractNativeLibs=\"true\" on <application> in the Android manifest (or jniLibs.useLegacyPackaging = true in Gradle), "
                + "or the classical estimator runs instead of the CNN.";
        }
    }
}
