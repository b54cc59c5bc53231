using EnvLight;
using UnityEngine;

/// <summary>
/// An arrow along the estimated main light (the direction the light travels), tinted with its colour:
/// a visible object in the Game view (built from primitives with the material EnvLightDemo gives it,
/// a copy of the scene's lit material) and a ray in the Scene view.
/// </summary>
public class EnvLightLightGizmo : MonoBehaviour
{
    [SerializeField] EnvLightManager m_Manager;
    [SerializeField] float m_Length = 0.3f;

    Transform m_Arrow;
    Material m_Material;
    Vector3 m_Direction = Vector3.down;
    Color m_Color = Color.white;

    public EnvLightManager manager { get { return m_Manager; } set { m_Manager = value; } }
    /// <summary>The arrow's material (owned by whoever created it); null = Unity's default material.</summary>
    public Material material { get { return m_Material; } set { m_Material = value; } }

    void Start()
    {
        m_Arrow = new GameObject("arrow").transform;
        m_Arrow.SetParent(transform, false);
        var shaft = GameObject.CreatePrimitive(PrimitiveType.Cube);
        shaft.transform.SetParent(m_Arrow, false);
        shaft.transform.localScale = new Vector3(0.015f, 0.015f, m_Length);
        shaft.transform.localPosition = new Vector3(0f, 0f, m_Length * 0.5f);
        var head = GameObject.CreatePrimitive(PrimitiveType.Cube);
        head.transform.SetParent(m_Arrow, false);
        head.transform.localScale = new Vector3(0.045f, 0.045f, 0.045f);
        head.transform.localPosition = new Vector3(0f, 0f, m_Length);
        foreach (var r in m_Arrow.GetComponentsInChildren<Renderer>())
        {
            if (m_Material != null) r.sharedMaterial = m_Material;
            r.shadowCastingMode = UnityEngine.Rendering.ShadowCastingMode.Off;
        }
        // The arrow is a marker, not a probe target: keep it out of the estimate-driven lighting.
        foreach (var c in m_Arrow.GetComponentsInChildren<Collider>()) Destroy(c);
    }

    void Update()
    {
        var m = m_Manager != null ? m_Manager : EnvLightManager.active;
        if (m == null || !m.currentEstimate.HasValue) { if (m_Arrow != null) m_Arrow.gameObject.SetActive(false); return; }
        var e = m.currentEstimate.Value;
        if (!e.mainLightDirection.HasValue) { if (m_Arrow != null) m_Arrow.gameObject.SetActive(false); return; }
        m_Direction = e.mainLightDirection.Value;
        m_Color = e.mainLightColor.HasValue ? e.mainLightColor.Value.gamma : Color.white;   // linear -> sRGB for a material colour
        if (m_Arrow == null) return;
        m_Arrow.gameObject.SetActive(true);
        // Placed up-light of the objects, pointing the way the light travels.
        m_Arrow.rotation = Quaternion.LookRotation(m_Direction);
        m_Arrow.position = transform.position - m_Direction * m_Length;
        if (m_Material != null) m_Material.color = m_Color;
    }

    void OnDrawGizmos()
    {
        Gizmos.color = m_Color;
        Gizmos.DrawRay(transform.position - m_Direction * m_Length, m_Direction * m_Length);
    }
}
