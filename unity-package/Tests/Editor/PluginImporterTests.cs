// Editor-only: the native plugins are imported for the platforms the package documents.
using System.IO;
using NUnit.Framework;
using UnityEditor;

namespace EnvLight.Editor.Tests
{
    [TestFixture]
    public class PluginImporterTests
    {
        const string Root = "Packages/com.envlight.lighting/Runtime/Plugins/";

        static PluginImporter Importer(string relative)
        {
            var importer = AssetImporter.GetAtPath(Root + relative) as PluginImporter;
            if (importer == null) Assert.Ignore(Root + relative + " is not in the project (build it with scripts/build_unity_plugins.sh, or for Android/iOS scripts/copy_unity_plugins.sh)");
            return importer;
        }

        [Test]
        public void LinuxPluginIsForTheEditorAndStandaloneLinux64Only()
        {
            var p = Importer("Linux/x86_64/libenvlight.so");
            Assert.IsTrue(p.GetCompatibleWithPlatform(BuildTarget.StandaloneLinux64));
            Assert.IsFalse(p.GetCompatibleWithPlatform(BuildTarget.StandaloneWindows64));
            Assert.IsFalse(p.GetCompatibleWithPlatform(BuildTarget.Android));
            Assert.IsFalse(p.GetCompatibleWithPlatform(BuildTarget.iOS));
            Assert.IsTrue(p.GetCompatibleWithEditor());
            Assert.AreEqual("Linux", p.GetEditorData("OS"));
        }

        [Test]
        public void WindowsPluginsAreForTheEditorAndStandaloneWin64Only()
        {
            foreach (var name in new[] { "Windows/x86_64/envlight.dll", "Windows/x86_64/onnxruntime.dll" })
            {
                var p = Importer(name);
                Assert.IsTrue(p.GetCompatibleWithPlatform(BuildTarget.StandaloneWindows64), name);
                Assert.IsFalse(p.GetCompatibleWithPlatform(BuildTarget.StandaloneLinux64), name);
                Assert.IsFalse(p.GetCompatibleWithPlatform(BuildTarget.Android), name);
                Assert.IsTrue(p.GetCompatibleWithEditor(), name);
                Assert.AreEqual("Windows", p.GetEditorData("OS"), name);
            }
        }

        [Test]
        public void AndroidPluginIsArm64()
        {
            var p = Importer("Android/arm64-v8a/libenvlight.so");
            Assert.IsTrue(p.GetCompatibleWithPlatform(BuildTarget.Android));
            Assert.AreEqual("ARM64", p.GetPlatformData(BuildTarget.Android, "CPU"));
            Assert.IsFalse(p.GetCompatibleWithEditor());
        }

        [Test]
        public void IosPluginIsTheStaticLibrary()
        {
            var p = Importer("iOS/libenvlight.a");
            Assert.IsTrue(p.GetCompatibleWithPlatform(BuildTarget.iOS));
            Assert.IsFalse(p.GetCompatibleWithEditor());
        }

        [Test]
        public void PackageManifestNamesThePackage()
        {
            var json = File.ReadAllText(Path.GetFullPath("Packages/com.envlight.lighting/package.json"));
            StringAssert.Contains("\"name\": \"com.envlight.lighting\"", json);
        }
    }
}
