// COMPILE-TIME STAND-IN for UnityEditor (see ../README.md): declarations only, no behaviour.
// Signatures from the Unity 2022.3 Scripting Reference.
#pragma warning disable 67, 649, 169
using System;
using UnityEngine;

namespace UnityEditor
{
    static class Stub { public static Exception NotUnity() { return new NotImplementedException("compile-time stub, not Unity"); } }

    public enum MessageType { None = 0, Info = 1, Warning = 2, Error = 3 }
    public enum BuildTarget { StandaloneOSX = 2, StandaloneWindows = 5, iOS = 9, Android = 13, StandaloneWindows64 = 19, StandaloneLinux64 = 24 }

    public class CustomEditor : Attribute { public CustomEditor(Type inspectedType) { } }

    public class SerializedProperty : IDisposable
    {
        internal SerializedProperty() { }
        public void Dispose() { }
        public UnityEngine.Object objectReferenceValue { get { throw Stub.NotUnity(); } set { } }
    }

    public class SerializedObject : IDisposable
    {
        public void Dispose() { }
        public SerializedObject(UnityEngine.Object obj) { throw Stub.NotUnity(); }
        public bool ApplyModifiedProperties() { throw Stub.NotUnity(); }
        public void Update() { throw Stub.NotUnity(); }
        public SerializedProperty FindProperty(string propertyPath) { throw Stub.NotUnity(); }
    }

    public class Editor : ScriptableObject
    {
        public UnityEngine.Object target { get { throw Stub.NotUnity(); } set { } }
        public SerializedObject serializedObject { get { throw Stub.NotUnity(); } }
        public bool DrawDefaultInspector() { throw Stub.NotUnity(); }
        public virtual void OnInspectorGUI() { throw Stub.NotUnity(); }
        public virtual bool RequiresConstantRepaint() { throw Stub.NotUnity(); }
    }

    [AttributeUsage(AttributeTargets.Method, AllowMultiple = true)]
    public sealed class MenuItem : Attribute { public MenuItem(string itemName, bool isValidateFunction, int priority) { } }

    public class Undo { public static void RegisterCreatedObjectUndo(UnityEngine.Object objectToUndo, string name) { throw Stub.NotUnity(); } }

    public sealed class Selection { public static GameObject activeGameObject { get { throw Stub.NotUnity(); } set { } } }

    public sealed class EditorStyles { public static GUIStyle boldLabel { get { throw Stub.NotUnity(); } } }

    public sealed class EditorGUIUtility : GUIUtility { public static float singleLineHeight { get { throw Stub.NotUnity(); } } }

    public sealed class EditorGUI
    {
        public static void DrawPreviewTexture(Rect position, Texture image) { throw Stub.NotUnity(); }
    }

    public sealed class EditorGUILayout
    {
        public static void HelpBox(string message, MessageType type) { throw Stub.NotUnity(); }
        public static void Space() { throw Stub.NotUnity(); }
        public static void LabelField(string label, GUIStyle style, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static void LabelField(string label, string label2, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static void LabelField(string label, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static Vector3 Vector3Field(string label, Vector3 value, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static Color ColorField(string label, Color value, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static float FloatField(string label, float value, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static bool Foldout(bool foldout, string content) { throw Stub.NotUnity(); }
        public static Rect BeginHorizontal(params GUILayoutOption[] options) { throw Stub.NotUnity(); }
        public static void EndHorizontal() { throw Stub.NotUnity(); }
        public static void SelectableLabel(string text, params GUILayoutOption[] options) { throw Stub.NotUnity(); }
    }

    public class AssetImporter : UnityEngine.Object
    {
        public static AssetImporter GetAtPath(string path) { throw Stub.NotUnity(); }
    }

    public sealed class PluginImporter : AssetImporter
    {
        public bool GetCompatibleWithPlatform(BuildTarget platform) { throw Stub.NotUnity(); }
        public bool GetCompatibleWithEditor() { throw Stub.NotUnity(); }
        public string GetEditorData(string key) { throw Stub.NotUnity(); }
        public string GetPlatformData(BuildTarget platform, string key) { throw Stub.NotUnity(); }
    }
}

namespace UnityEditor.Build
{
    public interface IOrderedCallback { int callbackOrder { get; } }
    public interface IPreprocessBuildWithReport : IOrderedCallback { void OnPreprocessBuild(UnityEditor.Build.Reporting.BuildReport report); }
    public class BuildFailedException : Exception { public BuildFailedException(string message) : base(message) { } }
}

namespace UnityEditor.Build.Reporting
{
    public struct BuildSummary { public UnityEditor.BuildTarget platform { get { throw UnityEditor.Stub.NotUnity(); } } }
    public sealed class BuildReport : UnityEngine.Object { internal BuildReport() { } public BuildSummary summary { get { throw UnityEditor.Stub.NotUnity(); } } }
}
