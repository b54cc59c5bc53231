using System;
using System.Collections;
using UnityEngine.Networking;

namespace EnvLight
{
    /// <summary>
    /// Reads a file that lies inside the app package (Android's StreamingAssets are in the APK:
    /// jar:file://…!/assets/…), which only UnityWebRequest can open. The bytes are then written to the
    /// app's cache folder by <see cref="ModelLocation.WriteAtomically"/>, the one file EnvLight writes.
    /// </summary>
    internal static class ModelFile
    {
        public static IEnumerator Download(string url, Action<byte[], string> done)
        {
            using (var request = UnityWebRequest.Get(url))
            {
                yield return request.SendWebRequest();
                if (request.result != UnityWebRequest.Result.Success)
                    done(null, string.IsNullOrEmpty(request.error) ? request.result.ToString() : request.error);
                else
                    done(request.downloadHandler.data, null);
            }
        }
    }
}
