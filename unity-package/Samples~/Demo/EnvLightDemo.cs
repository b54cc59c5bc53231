using EnvLight;
using UnityEngine;
using UnityEngine.Rendering;

/// <summary>
/// Demo for the EnvLight package. Builds its test objects at start with the ACTIVE render pipeline's
/// default lit material (URP Lit, HDRP Lit, or Standard in the Built-in RP), so nothing renders pink
/// in URP; slowly turns them so the lighting is easy to judge; keys (legacy Input Manager only):
/// B = blend to the authored lighting, +/- = intensity multiplier.
/// </summary>
public class EnvLightDemo : MonoBehaviour
{
    [SerializeField] EnvLightManager m_Manager;
    [SerializeField] float m_DegreesPerSecond = 20f;
    [Tooltip("Where the test objects are placed, relative to the camera at start (metres).")]
    [SerializeField] Vector3 m_Offset = new Vector3(0f, -0.3f, 1.5f);

    Transform m_Turntable;

    /// <summary>A lit material for the pipeline in use: its default material, else Standard.</summary>
    public static Material CreateLitMaterial(Color color)
    {
        Material m = null;
        var pipeline = GraphicsSettings.currentRenderPipeline;
        if (pipeline != null && pipeline.defaultMaterial != null) m = new Material(pipeline.defaultMaterial);
        if (m == null)
        {
            var shader = Shader.Find(pipeline != null ? "Universal Render Pipeline/Lit" : "Standard");
            if (shader == null) shader = Shader.Find("Standard");
            m = new Material(shader);
        }
        m.color = color;         // [MainColor]: _BaseColor in URP/HDRP, _Color in Standard
        return m;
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
        sphere.transform.localPosition = new Vector3(-0.35f, 0f, 0f);
        sphere.transform.localScale = Vector3.one * 0.4f;
        sphere.GetComponent<Renderer>().sharedMaterial = CreateLitMaterial(new Color(0.9f, 0.9f, 0.9f, 1f));

        var cube = GameObject.CreatePrimitive(PrimitiveType.Cube);
        cube.name = "Grey cube (EnvLightProbeTarget: its own SH)";
        cube.transform.SetParent(m_Turntable, false);
        cube.transform.localPosition = new Vector3(0.35f, 0f, 0f);
        cube.transform.localScale = Vector3.one * 0.3f;
        cube.GetComponent<Renderer>().sharedMaterial = CreateLitMaterial(new Color(0.6f, 0.6f, 0.6f, 1f));
        cube.AddComponent<EnvLightProbeTarget>();

        var gizmo = new GameObject("Main light direction");
        gizmo.transform.SetParent(m_Turntable, false);
        gizmo.transform.localPosition = new Vector3(0f, 0.45f, 0f);
        var g = gizmo.AddComponent<EnvLightLightGizmo>();
        g.manager = m_Manager;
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
