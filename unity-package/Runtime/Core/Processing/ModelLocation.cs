// Where the native library can read a model file from. On Android (Quest included)
// Application.streamingAssetsPath is "jar:file:///…/base.apk!/assets": the file is inside the APK
// and fopen() cannot open it, so envlight_estimator_new failed with ENVLIGHT_ERR_IO and, with
// fallback on, the app silently ran the classical estimator. Such a model is first copied to the
// app's cache folder (Application.temporaryCachePath/envlight/) — the one file EnvLight writes,
// documented in the package docs — and the estimator reads the copy.
// Pure C# (paths and file I/O only); the Unity side downloads the bytes with UnityWebRequest.
using System;
using System.IO;

namespace EnvLight
{
    public struct ModelSourcePlan
    {
        /// <summary>True when the model must be copied out of an archive (APK) before the library can open it.</summary>
        public bool NeedsCopy;
        /// <summary>URL (NeedsCopy) or file path of the model as shipped.</summary>
        public string Source;
        /// <summary>The path handed to the native library (the cache copy when NeedsCopy).</summary>
        public string NativePath;
    }

    public static class ModelLocation
    {
        /// <summary>Sub-folder of the cache folder that holds copied models.</summary>
        public const string CacheFolder = "envlight";

        /// <summary>True for streamingAssetsPath values that are URLs into an archive (Android's jar:file://…!/…) or a web server.</summary>
        public static bool IsArchiveOrUrl(string path)
        {
            if (string.IsNullOrEmpty(path)) return false;
            return path.StartsWith("jar:", StringComparison.OrdinalIgnoreCase) || path.Contains("://") || path.Contains(".apk!") || path.Contains(".obb!");
        }

        /// <summary>
        /// Plans the model path. <paramref name="relativeFile"/> is relative to StreamingAssets and must not
        /// leave it (no rooted path, no ".."), so the copy can only land inside <paramref name="cacheDirectory"/>/envlight.
        /// </summary>
        public static ModelSourcePlan Plan(string streamingAssetsPath, string relativeFile, string cacheDirectory)
        {
            if (string.IsNullOrEmpty(relativeFile)) throw new ArgumentException("no model file", "relativeFile");
            string rel = relativeFile.Replace('\\', '/').TrimStart('/');
            if (Path.IsPathRooted(relativeFile) || rel.Split('/').Length == 0 || Array.IndexOf(rel.Split('/'), "..") >= 0)
                throw new ArgumentException("the model file must be a path inside StreamingAssets: " + relativeFile, "relativeFile");
            if (string.IsNullOrEmpty(streamingAssetsPath)) throw new ArgumentException("no StreamingAssets path", "streamingAssetsPath");
            var plan = new ModelSourcePlan();
            if (IsArchiveOrUrl(streamingAssetsPath))
            {
                if (string.IsNullOrEmpty(cacheDirectory)) throw new ArgumentException("a cache folder is needed to copy the model out of " + streamingAssetsPath, "cacheDirectory");
                plan.NeedsCopy = true;
                plan.Source = streamingAssetsPath.TrimEnd('/') + "/" + rel;
                plan.NativePath = Path.Combine(Path.Combine(cacheDirectory, CacheFolder), rel.Replace('/', Path.DirectorySeparatorChar));
            }
            else
            {
                plan.Source = Path.Combine(streamingAssetsPath, rel.Replace('/', Path.DirectorySeparatorChar));
                plan.NativePath = plan.Source;
            }
            return plan;
        }

        /// <summary>
        /// Writes <paramref name="bytes"/> to <paramref name="path"/> through a temporary file and a rename, so a
        /// crash never leaves a truncated model that the next launch would try to load. Skips the write when
        /// the file already holds exactly these bytes (the copy happens on every start).
        /// </summary>
        public static bool WriteAtomically(string path, byte[] bytes)
        {
            if (bytes == null || bytes.Length == 0) throw new ArgumentException("no model bytes", "bytes");
            if (File.Exists(path) && SameContent(path, bytes)) return false;
            var dir = Path.GetDirectoryName(path);
            if (!string.IsNullOrEmpty(dir)) Directory.CreateDirectory(dir);
            string tmp = path + ".tmp";
            File.WriteAllBytes(tmp, bytes);
            if (File.Exists(path)) File.Delete(path);
            File.Move(tmp, path);
            return true;
        }

        static bool SameContent(string path, byte[] bytes)
        {
            var info = new FileInfo(path);
            if (info.Length != bytes.Length) return false;
            var existing = File.ReadAllBytes(path);
            for (int i = 0; i < existing.Length; i++) if (existing[i] != bytes[i]) return false;
            return true;
        }
    }
}
