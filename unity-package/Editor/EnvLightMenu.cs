using UnityEditor;
using UnityEngine;

namespace EnvLight.Editor
{
    /// <summary>GameObject > EnvLight menu: creates a wired-up manager with a frame source.</summary>
    public static class EnvLightMenu
    {
        [MenuItem("GameObject/EnvLight/Manager with WebCam Source", false, 10)]
        static void CreateWithWebCam() { Create<WebCamFrameSource>("EnvLight (WebCam)"); }

        [MenuItem("GameObject/EnvLight/Manager with Texture Source", false, 11)]
        static void CreateWithTexture() { Create<TextureFrameSource>("EnvLight (Texture)"); }

        static void Create<TSource>(string name) where TSource : MonoBehaviour, IEnvLightFrameSource
        {
            var go = new GameObject(name);
            Undo.RegisterCreatedObjectUndo(go, "Create " + name);
            var source = go.AddComponent<TSource>();
            var manager = go.AddComponent<EnvLightManager>();
            var so = new SerializedObject(manager);
            so.FindProperty("m_FrameSource").objectReferenceValue = source;
            if (Camera.main != null) so.FindProperty("m_Camera").objectReferenceValue = Camera.main;
            so.ApplyModifiedProperties();
            Selection.activeGameObject = go;
        }
    }
}
