using System.IO;
using UnityEditor;
using UnityEditor.Build;
using UnityEditor.Build.Reporting;
using UnityEngine;

namespace EnvLight.Editor
{
    /// <summary>
    /// Checks the native plugins before a player build. iOS links the static library into the player
    /// (DllImport("__Internal")), so a missing libenvlight.a would only surface as undefined symbols at
    /// the Xcode link: the build stops here with instructions instead. On other platforms a missing
    /// library only switches estimation off at run time, so it is a warning.
    /// </summary>
    public sealed class EnvLightBuildChecks : IPreprocessBuildWithReport
    {
        const string PackageRoot = "Packages/com.envlight.lighting/";

        public int callbackOrder { get { return 0; } }

        public void OnPreprocessBuild(BuildReport report)
        {
            PluginPlatform platform;
            if (report.summary.platform == BuildTarget.StandaloneOSX)
            {
                Debug.LogWarning("EnvLight: there is no macOS plugin (Documentation~/index.md, Platforms); lighting estimation will be off in this player.");
                return;
            }
            if (!TryMap(report.summary.platform, out platform)) return;
            bool fatal;
            var message = PluginLayout.Check(platform, Exists, out fatal);
            if (message == null) return;
            if (fatal) throw new BuildFailedException(message);
            Debug.LogWarning(message);
        }

        static bool Exists(string packageRelativePath)
        {
            // Path.GetFullPath resolves Packages/<name>/ to the package's real folder (embedded, local or cached).
            return File.Exists(Path.GetFullPath(PackageRoot + packageRelativePath));
        }

        public static bool TryMap(BuildTarget target, out PluginPlatform platform)
        {
            switch (target)
            {
                case BuildTarget.StandaloneLinux64: platform = PluginPlatform.LinuxX64; return true;
                case BuildTarget.StandaloneWindows64: platform = PluginPlatform.WindowsX64; return true;
                case BuildTarget.Android: platform = PluginPlatform.AndroidArm64; return true;
                case BuildTarget.iOS: platform = PluginPlatform.IOS; return true;
                default: platform = PluginPlatform.LinuxX64; return false;
            }
        }
    }
}
