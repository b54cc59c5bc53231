using EnvLight;
using UnityEngine;
using UnityEngine.Rendering;

/// <summary>
/// Demo for the EnvLight package. Builds its test objects at start from the lit material of the active
/// render pipeline, both referenced from the scene (EnvLightDemoBuiltInLit.mat: Standard, for the
/// Built-in RP; EnvLightDemoUniversalLit.mat: URP Lit), so a player build contains them and their
/// shaders and nothing renders pink or is looked up by name at run time (a white sphere for the
/// ambient probe and main light, a chrome and a rough metal sphere for the reflection probe, a cube
/// with its own SH); slowly turns them so the lighting is easy to judge; keys (legacy Input Manager only): B = blend to the authored lighting,
/// +/- = intensity multiplier.
/// </summary>
public class EnvLightDemo : MonoBehaviour
{
    [SerializeField] EnvLightManager m_Manager;
    [SerializeField] float m_DegreesPerSecond = 20f;
    [Tooltip("Where the test objects are placed, relative to the camera at start (metres).")]
    [SerializeField] Vector3 m_Offset = new Vector3(0f, -0.3f, 1.5f);
    [Tooltip("Lit material used with the Built-in Render Pipeline (Standard shader).")]
    [SerializeField] Material m_BuiltInLitMaterial;
    [Tooltip("Lit material used with the Universal Render Pipeline (URP Lit shader).")]
    [SerializeField] Material m_UniversalLitMaterial;

    Transform m_Turntable;
    readonly System.Collections.Generic.List<Material> m_Created = new System.Collections.Generic.List<Material>();
    bool m_MissingLogged;

    public Material builtInLitMaterial { get { return m_BuiltInLitMaterial; } set { m_BuiltInLitMaterial = value; } }
    public Material universalLitMaterial { get { return m_UniversalLitMaterial; } set { m_UniversalLitMaterial = value; } }

    /// <summary>The scene's lit material for the pipeline in use: Built-in RP without a pipeline asset, URP with one.</summary>
    public Material litMaterial { get { return GraphicsSettings.currentRenderPipeline == null ? m_BuiltInLitMaterial : m_UniversalLitMaterial; } }

    static readonly int s_Metallic = Shader.PropertyToID("_Metallic");
    // Standard calls its smoothness _Glossiness, URP Lit _Smoothness: both are set, the shader reads its own.
    static readonly int s_Glossiness = Shader.PropertyToID("_Glossiness");
    static readonly int s_Smoothness = Shader.PropertyToID("_Smoothness");

    /// <summary>A copy of <see cref="litMaterial"/> in <paramref name="color"/>, with the given metallic and smoothness
    /// (Standard and URP Lit alike), or null when the scene has none.</summary>
    public Material CreateLitMaterial(Color color, float metallic, float smoothness)
    {
        var m = CreateLitMaterial(color);
        if (m == null) return null;
        m.SetFloat(s_Metallic, metallic);
        m.SetFloat(s_Glossiness, smoothness);
        m.SetFloat(s_Smoothness, smoothness);
        return m;
    }

    /// <summary>A copy of <see cref="litMaterial"/> in <paramref name="color"/> (destroyed with the demo), or null when the scene has none.</summary>
    public Material CreateLitMaterial(Color color)
    {
        var template = litMaterial;
        if (template == null)
        {
            if (!m_MissingLogged)
                Debug.LogError("EnvLight demo: no lit material for the " + (GraphicsSettings.currentRenderPipeline == null ? "Built-in" : "Universal")
                    + " Render Pipeline is assigned (EnvLightDemo > Lit Material); the objects keep Unity's default material.", this);
            m_MissingLogged = true;
            return null;
        }
        var m = new Material(template);
        m.color = color;         // [MainColor]: _BaseColor in URP, _Color in Standard
        m_Created.Add(m);
        return m;
    }

    void OnDestroy()
    {
        foreach (var m in m_Created) if (m != null) Destroy(m);
        m_Created.Clear();
    }

    void Start()
    {
        if (m_Manager == null) m_Manager = EnvLightManager.active;
        var cam = Camera.main;
        var origin = cam != null ? cam.transform.position + cam.transform.rotation * m_Offset : m_Offset;
        m_Turntable = new GameObject("EnvLight demo objects").transform;
        m_Turntable.position = origin;

        var sphere = GameObject.CreatePrimitive(PrimitiveType.Sphere);
        sphere.name = "White sphere (ambient probe + main light)";
        sphere.transform.SetParent(m_Turntable, false);
        sphere.transform.localPosition = new Vector3(-0.6f, 0f, 0f);
        sphere.transform.localScale = Vector3.one * 0.4f;
        SetMaterial(sphere, CreateLitMaterial(new Color(0.9f, 0.9f, 0.9f, 1f)));

        // Glossy objects reflect the manager's reflection probe (the world probe's radiance): a mirror-like
        // metal, and a rough one that reads the blurred mip levels.
        var chrome = GameObject.CreatePrimitive(PrimitiveType.Sphere);
        chrome.name = "Chrome sphere (reflection probe, smoothness 0.95)";
        chrome.transform.SetParent(m_Turntable, false);
        chrome.transform.localPosition = new Vector3(-0.2f, 0f, 0f);
        chrome.transform.localScale = Vector3.one * 0.3f;
        SetMaterial(chrome, CreateLitMaterial(new Color(0.95f, 0.95f, 0.95f, 1f), 1f, 0.95f));

        var rough = GameObject.CreatePrimitive(PrimitiveType.Sphere);
        rough.name = "Rough metal sphere (reflection probe, smoothness 0.45)";
        rough.transform.SetParent(m_Turntable, false);
        rough.transform.localPosition = new Vector3(0.2f, 0f, 0f);
        rough.transform.localScale = Vector3.one * 0.3f;
        SetMaterial(rough, CreateLitMaterial(new Color(0.95f, 0.8f, 0.6f, 1f), 1f, 0.45f));

        var cube = GameObject.CreatePrimitive(PrimitiveType.Cube);
        cube.name = "Grey cube (EnvLightProbeTarget: its own SH)";
        cube.transform.SetParent(m_Turntable, false);
        cube.transform.localPosition = new Vector3(0.6f, 0f, 0f);
        cube.transform.localScale = Vector3.one * 0.3f;
        SetMaterial(cube, CreateLitMaterial(new Color(0.6f, 0.6f, 0.6f, 1f)));
        cube.AddComponent<EnvLightProbeTarget>();

        var gizmo = new GameObject("Main light direction");
        gizmo.transform.SetParent(m_Turntable, false);
        gizmo.transform.localPosition = new Vector3(0f, 0.45f, 0f);
        var g = gizmo.AddComponent<EnvLightLightGizmo>();
        g.manager = m_Manager;
        g.material = CreateLitMaterial(Color.white);
    }

    static void SetMaterial(GameObject go, Material m)
    {
        if (m != null) go.GetComponent<Renderer>().sharedMaterial = m;
    }

    void Update()
    {
        if (m_Turntable != null) m_Turntable.Rotate(Vector3.up, m_DegreesPerSecond * Time.deltaTime, Space.World);
        if (m_Manager == null) return;
#if ENABLE_LEGACY_INPUT_MANAGER
        // Keys only with the legacy Input Manager (projects on the Input System package alone would throw here).
        if (Input.GetKeyDown(KeyCode.B)) m_Manager.authoredBlend = m_Manager.authoredBlend > 0.5f ? 0f : 1f;
        if (Input.GetKeyDown(KeyCode.Equals) || Input.GetKeyDown(KeyCode.KeypadPlus)) m_Manager.intensityMultiplier *= 1.25f;
        if (Input.GetKeyDown(KeyCode.Minus) || Input.GetKeyDown(KeyCode.KeypadMinus)) m_Manager.intensityMultiplier /= 1.25f;
#endif
    }
}
