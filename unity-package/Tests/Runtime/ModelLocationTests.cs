// Android/Quest: a model in StreamingAssets lies inside the APK and must be copied out first.
using System;
using System.IO;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class ModelLocationTests
    {
        [Test]
        public void AndroidStreamingAssetsAreCopiedToTheCacheFolder()
        {
            var plan = ModelLocation.Plan("jar:file:///data/app/com.example-1/base.apk!/assets", "models/room.onnx", "/data/user/0/com.example/cache");
            Assert.IsTrue(plan.NeedsCopy);
            Assert.AreEqual("jar:file:///data/app/com.example-1/base.apk!/assets/models/room.onnx", plan.Source);
            Assert.AreEqual(Path.Combine(Path.Combine("/data/user/0/com.example/cache", "envlight"), Path.Combine("models", "room.onnx")), plan.NativePath);
        }

        [Test]
        public void DesktopStreamingAssetsAreReadInPlace()
        {
            var plan = ModelLocation.Plan("/home/u/Game_Data/StreamingAssets", "room.onnx", null);
            Assert.IsFalse(plan.NeedsCopy);
            Assert.AreEqual(Path.Combine("/home/u/Game_Data/StreamingAssets", "room.onnx"), plan.NativePath);
        }

        [Test]
        public void PathsOutsideStreamingAssetsAreRejected()
        {
            Assert.Throws<ArgumentException>(() => ModelLocation.Plan("jar:file:///a.apk!/assets", "../../secret.onnx", "/cache"));
            Assert.Throws<ArgumentException>(() => ModelLocation.Plan("/sa", "/etc/passwd", "/cache"));
            Assert.Throws<ArgumentException>(() => ModelLocation.Plan("jar:file:///a.apk!/assets", "m.onnx", null), "copying needs a cache folder");
        }

        [Test]
        public void CopyIsAtomicAndSkippedWhenUnchanged()
        {
            var dir = Path.Combine(Path.GetTempPath(), "envlight-model-test-" + Guid.NewGuid().ToString("N"));
            try
            {
                var path = Path.Combine(Path.Combine(dir, "envlight"), "m.onnx");
                Assert.IsTrue(ModelLocation.WriteAtomically(path, new byte[] { 1, 2, 3 }));
                CollectionAssert.AreEqual(new byte[] { 1, 2, 3 }, File.ReadAllBytes(path));
                Assert.IsFalse(ModelLocation.WriteAtomically(path, new byte[] { 1, 2, 3 }), "same bytes: not rewritten");
                Assert.IsTrue(ModelLocation.WriteAtomically(path, new byte[] { 9, 9 }), "an updated APK replaces the copy");
                CollectionAssert.AreEqual(new byte[] { 9, 9 }, File.ReadAllBytes(path));
                Assert.IsFalse(File.Exists(path + ".tmp"));
                Assert.AreEqual(1, Directory.GetFiles(Path.GetDirectoryName(path)).Length, "nothing else is written");
            }
            finally { if (Directory.Exists(dir)) Directory.Delete(dir, true); }
        }
    }
}
