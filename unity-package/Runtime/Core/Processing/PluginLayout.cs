// Where the package expects its native plugins, per player platform, and which are needed for
// what. The Editor's build check (EnvLightBuildChecks) uses it to stop an iOS build whose static
// library is missing BEFORE Xcode fails to link "__Internal" symbols, and to warn about the other
// platforms, where a missing library only turns estimation off at run time. A mono test checks
// that every path here has a committed .meta with the platform settings in unity-package.
using System;

namespace EnvLight
{
    public enum PluginPlatform { LinuxX64, WindowsX64, AndroidArm64, IOS }

    public struct PluginFile
    {
        /// <summary>Path relative to the package root.</summary>
        public string Path;
        /// <summary>True when the player cannot be built/linked without it (iOS static library).</summary>
        public bool RequiredToBuild;
        /// <summary>True when estimation cannot run without it (envlight itself; ONNX Runtime only enables the CNN).</summary>
        public bool RequiredToEstimate;

        public PluginFile(string path, bool requiredToBuild, bool requiredToEstimate)
        {
            Path = path; RequiredToBuild = requiredToBuild; RequiredToEstimate = requiredToEstimate;
        }
    }

    public static class PluginLayout
    {
        public const string Root = "Runtime/Plugins/";

        public static PluginFile[] FilesFor(PluginPlatform p)
        {
            switch (p)
            {
                case PluginPlatform.LinuxX64:
                    return new[] { new PluginFile(Root + "Linux/x86_64/libenvlight.so", false, true), new PluginFile(Root + "Linux/x86_64/libonnxruntime.so", false, false) };
                case PluginPlatform.WindowsX64:
                    return new[] { new PluginFile(Root + "Windows/x86_64/envlight.dll", false, true), new PluginFile(Root + "Windows/x86_64/onnxruntime.dll", false, false) };
                case PluginPlatform.AndroidArm64:
                    return new[] { new PluginFile(Root + "Android/arm64-v8a/libenvlight.so", false, true), new PluginFile(Root + "Android/arm64-v8a/libonnxruntime.so", false, false) };
                case PluginPlatform.IOS:
                    // DllImport("__Internal"): without the static library the Xcode link fails on every envlight_* symbol.
                    return new[] { new PluginFile(Root + "iOS/libenvlight.a", true, true) };
                default:
                    throw new ArgumentOutOfRangeException("p");
            }
        }

        /// <summary>
        /// A build-time verdict for <paramref name="p"/>: null when everything is present, else a message;
        /// <paramref name="fatal"/> is true when the build must stop (a RequiredToBuild file is missing).
        /// </summary>
        public static string Check(PluginPlatform p, Func<string, bool> exists, out bool fatal)
        {
            fatal = false;
            string message = null;
            foreach (var f in FilesFor(p))
            {
                if (exists(f.Path)) continue;
                string what = f.RequiredToBuild
                    ? "the player cannot be linked without it (the binding uses DllImport(\"__Internal\"))"
                    : f.RequiredToEstimate ? "lighting estimation will be off in the player" : "the player will use the classical estimator (no ONNX Runtime)";
                message = (message == null ? "" : message + "\n") + "EnvLight: missing native plugin " + f.Path + ": " + what + ". Build it as described in Documentation~/index.md (scripts/build_unity_plugins.sh).";
                fatal |= f.RequiredToBuild;
            }
            return message;
        }
    }
}
