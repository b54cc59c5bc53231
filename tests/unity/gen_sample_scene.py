#!/usr/bin/env python3
"""Writes unity-package/Samples~/Demo/EnvLightDemo.unity (Unity YAML, scene format 2022.3) and the two
lit materials the scene references (EnvLightDemoBuiltInLit.mat: Built-in RP Standard;
EnvLightDemoUniversalLit.mat: URP Lit).

The materials are assets referenced from the scene, so a player build contains them and their
shaders: nothing is looked up by name at run time (Shader.Find finds only shaders that happen to be
in the build; RenderPipelineAsset.defaultMaterial is editor-only in URP). Script and material
references use the deterministic GUIDs of gen_metas.py, so the scene stays valid when the metas are
regenerated. check_unity_metas.py verifies every referenced script and material GUID exists.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from gen_metas import guid_for  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "unity-package"))
OUT = os.path.join(ROOT, "Samples~", "Demo", "EnvLightDemo.unity")

MANAGER = guid_for("Runtime/EnvLightManager.cs")
WEBCAM = guid_for("Runtime/Frames/WebCamFrameSource.cs")
TARGET = guid_for("Runtime/Lighting/EnvLightProbeTarget.cs")
DEMO = guid_for("Samples~/Demo/EnvLightDemo.cs")
OVERLAY = guid_for("Samples~/Demo/EnvLightDebugOverlay.cs")
BUILTIN_MAT = "Samples~/Demo/EnvLightDemoBuiltInLit.mat"
URP_MAT = "Samples~/Demo/EnvLightDemoUniversalLit.mat"

# Shader references as Unity serializes them: the built-in Standard shader (a built-in resource) and
# URP's Lit.shader (the GUID of com.unity.render-pipelines.universal/Shaders/Lit.shader).
STANDARD_SHADER = "{fileID: 46, guid: 0000000000000000f000000000000000, type: 0}"
URP_LIT_SHADER = "{fileID: 4800000, guid: 933532a4fcc9baf4fa0491de14d08ed7, type: 3}"


def material(name, shader, color_property):
    """A minimal Material asset (serializedVersion 8, as 2022.3 writes it); Unity fills in the rest."""
    return f"""%YAML 1.1
%TAG !u! tag:unity3d.com,2011:
--- !u!21 &2100000
Material:
  serializedVersion: 8
  m_ObjectHideFlags: 0
  m_CorrespondingSourceObject: {{fileID: 0}}
  m_PrefabInstance: {{fileID: 0}}
  m_PrefabAsset: {{fileID: 0}}
  m_Name: {name}
  m_Shader: {shader}
  m_ValidKeywords: []
  m_InvalidKeywords: []
  m_LightmapFlags: 4
  m_EnableInstancingVariants: 0
  m_DoubleSidedGI: 0
  m_CustomRenderQueue: -1
  stringTagMap: {{}}
  disabledShaderPasses: []
  m_SavedProperties:
    serializedVersion: 3
    m_TexEnvs: []
    m_Ints: []
    m_Floats:
    - _Glossiness: 0.3
    - _Smoothness: 0.3
    - _Metallic: 0
    m_Colors:
    - {color_property}: {{r: 1, g: 1, b: 1, a: 1}}
  m_BuildTextureStacks: []
"""


def material_ref(rel):
    return "{fileID: 2100000, guid: %s, type: 2}" % guid_for(rel)


def header(cls, fid, type_name, go=None):
    """The lines every serialized object starts with: its class and file id, its type, the
    prefab links (none here) and, for a component, the GameObject it belongs to."""
    s = f"""--- !u!{cls} &{fid}
{type_name}:
  m_ObjectHideFlags: 0
  m_CorrespondingSourceObject: {{fileID: 0}}
  m_PrefabInstance: {{fileID: 0}}
  m_PrefabAsset: {{fileID: 0}}
"""
    return s if go is None else s + f"  m_GameObject: {{fileID: {go}}}\n"


def game_object(fid, name, components):
    comps = "\n".join("  - component: {fileID: %d}" % c for c in components)
    return header(1, fid, "GameObject") + f"""  serializedVersion: 6
  m_Component:
{comps}
  m_Layer: 0
  m_Name: {name}
  m_TagString: {"MainCamera" if name == "Main Camera" else "Untagged"}
  m_Icon: {{fileID: 0}}
  m_NavMeshLayer: 0
  m_StaticEditorFlags: 0
  m_IsActive: 1
"""


def transform(fid, go, pos, rot=(0, 0, 0, 1), scale=(1, 1, 1), order=0):
    return header(4, fid, "Transform", go) + f"""  serializedVersion: 2
  m_LocalRotation: {{x: {rot[0]}, y: {rot[1]}, z: {rot[2]}, w: {rot[3]}}}
  m_LocalPosition: {{x: {pos[0]}, y: {pos[1]}, z: {pos[2]}}}
  m_LocalScale: {{x: {scale[0]}, y: {scale[1]}, z: {scale[2]}}}
  m_ConstrainProportionsScale: 0
  m_Children: []
  m_Father: {{fileID: 0}}
  m_RootOrder: {order}
  m_LocalEulerAnglesHint: {{x: 0, y: 0, z: 0}}
"""


def mono(fid, go, guid, fields):
    body = "".join("  %s: %s\n" % kv for kv in fields)
    return header(114, fid, "MonoBehaviour", go) + f"""  m_Enabled: 1
  m_EditorHideFlags: 0
  m_Script: {{fileID: 11500000, guid: {guid}, type: 3}}
  m_Name: 
  m_EditorClassIdentifier: 
{body}"""


HEADER = """%YAML 1.1
%TAG !u! tag:unity3d.com,2011:
--- !u!29 &1
OcclusionCullingSettings:
  m_ObjectHideFlags: 0
  serializedVersion: 2
  m_OcclusionBakeSettings:
    smallestOccluder: 5
    smallestHole: 0.25
    backfaceThreshold: 100
  m_SceneGUID: 00000000000000000000000000000000
  m_OcclusionCullingData: {fileID: 0}
--- !u!104 &2
RenderSettings:
  m_ObjectHideFlags: 0
  serializedVersion: 9
  m_Fog: 0
  m_FogColor: {r: 0.5, g: 0.5, b: 0.5, a: 1}
  m_FogMode: 3
  m_FogDensity: 0.01
  m_LinearFogStart: 0
  m_LinearFogEnd: 300
  m_AmbientSkyColor: {r: 0.212, g: 0.227, b: 0.259, a: 1}
  m_AmbientEquatorColor: {r: 0.114, g: 0.125, b: 0.133, a: 1}
  m_AmbientGroundColor: {r: 0.047, g: 0.043, b: 0.035, a: 1}
  m_AmbientIntensity: 1
  m_AmbientMode: 0
  m_SubtractiveShadowColor: {r: 0.42, g: 0.478, b: 0.627, a: 1}
  m_SkyboxMaterial: {fileID: 10304, guid: 0000000000000000f000000000000000, type: 0}
  m_HaloStrength: 0.5
  m_FlareStrength: 1
  m_FlareFadeSpeed: 3
  m_HaloTexture: {fileID: 0}
  m_SpotCookie: {fileID: 10001, guid: 0000000000000000e000000000000000, type: 0}
  m_DefaultReflectionMode: 0
  m_DefaultReflectionResolution: 128
  m_ReflectionBounces: 1
  m_ReflectionIntensity: 1
  m_CustomReflection: {fileID: 0}
  m_Sun: {fileID: 0}
  m_IndirectSpecularColor: {r: 0, g: 0, b: 0, a: 1}
  m_UseRadianceAmbientProbe: 0
--- !u!157 &3
LightmapSettings:
  m_ObjectHideFlags: 0
  serializedVersion: 12
  m_GIWorkflowMode: 1
  m_GISettings:
    serializedVersion: 2
    m_BounceScale: 1
    m_IndirectOutputScale: 1
    m_AlbedoBoost: 1
    m_EnvironmentLightingMode: 0
    m_EnableBakedLightmaps: 0
    m_EnableRealtimeLightmaps: 0
  m_LightmapEditorSettings:
    serializedVersion: 12
    m_Resolution: 2
    m_BakeResolution: 40
    m_AtlasSize: 1024
    m_AO: 0
    m_AOMaxDistance: 1
    m_CompAOExponent: 1
    m_CompAOExponentDirect: 0
    m_ExtractAmbientOcclusion: 0
    m_Padding: 2
    m_LightmapParameters: {fileID: 0}
    m_LightmapsBakeMode: 1
    m_TextureCompression: 1
    m_FinalGather: 0
    m_FinalGatherFiltering: 1
    m_FinalGatherRayCount: 256
    m_ReflectionCompression: 2
    m_MixedBakeMode: 2
    m_BakeBackend: 1
    m_PVRSampling: 1
    m_PVRDirectSampleCount: 32
    m_PVRSampleCount: 512
    m_PVRBounces: 2
    m_PVREnvironmentSampleCount: 256
    m_PVREnvironmentReferencePointCount: 2048
    m_PVRFilteringMode: 1
    m_PVRDenoiserTypeDirect: 1
    m_PVRDenoiserTypeIndirect: 1
    m_PVRDenoiserTypeAO: 1
    m_PVRFilterTypeDirect: 0
    m_PVRFilterTypeIndirect: 0
    m_PVRFilterTypeAO: 0
    m_PVREnvironmentMIS: 1
    m_PVRCulling: 1
    m_PVRFilteringGaussRadiusDirect: 1
    m_PVRFilteringGaussRadiusIndirect: 5
    m_PVRFilteringGaussRadiusAO: 2
    m_PVRFilteringAtrousPositionSigmaDirect: 0.5
    m_PVRFilteringAtrousPositionSigmaIndirect: 2
    m_PVRFilteringAtrousPositionSigmaAO: 1
    m_ExportTrainingData: 0
    m_TrainingDataDestination: TrainingData
    m_LightProbeSampleCountMultiplier: 4
  m_LightingDataAsset: {fileID: 0}
  m_LightingSettings: {fileID: 0}
--- !u!196 &4
NavMeshSettings:
  serializedVersion: 2
  m_ObjectHideFlags: 0
  m_BuildSettings:
    serializedVersion: 2
    agentTypeID: 0
    agentRadius: 0.5
    agentHeight: 2
    agentSlope: 45
    agentClimb: 0.4
    ledgeDropHeight: 0
    maxJumpAcrossDistance: 0
    minRegionArea: 2
    manualCellSize: 0
    cellSize: 0.16666667
    manualTileSize: 0
    tileSize: 256
    accuratePlacement: 0
    maxJobWorkers: 0
    preserveTilesOutsideBounds: 0
    debug:
      m_Flags: 0
  m_NavMeshData: {fileID: 0}
"""


def main():
    parts = [HEADER]
    # Main Camera
    parts.append(game_object(100, "Main Camera", [101, 102, 103]))
    parts.append(transform(101, 100, (0, 1, -3), order=0))
    parts.append(header(20, 102, "Camera", 100) + """  m_Enabled: 1
  serializedVersion: 2
  m_ClearFlags: 1
  m_BackGroundColor: {r: 0.19215687, g: 0.3019608, b: 0.4745098, a: 0}
  m_projectionMatrixMode: 1
  m_GateFitMode: 2
  m_FOVAxisMode: 0
  m_SensorSize: {x: 36, y: 24}
  m_LensShift: {x: 0, y: 0}
  m_FocalLength: 50
  m_NormalizedViewPortRect:
    serializedVersion: 2
    x: 0
    y: 0
    width: 1
    height: 1
  near clip plane: 0.1
  far clip plane: 100
  field of view: 60
  orthographic: 0
  orthographic size: 5
  m_Depth: -1
  m_CullingMask:
    serializedVersion: 2
    m_Bits: 4294967295
  m_RenderingPath: -1
  m_TargetTexture: {fileID: 0}
  m_TargetDisplay: 0
  m_TargetEye: 3
  m_HDR: 1
  m_AllowMSAA: 1
  m_AllowDynamicResolution: 0
  m_ForceIntoRT: 0
  m_OcclusionCulling: 1
  m_StereoConvergence: 10
  m_StereoSeparation: 0.022
""" + header(81, 103, "AudioListener", 100) + """  m_Enabled: 1
""")
    # Directional light
    parts.append(game_object(200, "Directional Light", [201, 202]))
    parts.append(transform(201, 200, (0, 3, 0), rot=(0.40821788, -0.23456968, 0.10938163, 0.8754261), order=1))
    parts.append(header(108, 202, "Light", 200) + """  m_Enabled: 1
  serializedVersion: 10
  m_Type: 1
  m_Shape: 0
  m_Color: {r: 1, g: 0.95686275, b: 0.8392157, a: 1}
  m_Intensity: 1
  m_Range: 10
  m_SpotAngle: 30
  m_InnerSpotAngle: 21.80208
  m_CookieSize: 10
  m_Shadows:
    m_Type: 2
    m_Resolution: -1
    m_CustomResolution: -1
    m_Strength: 1
    m_Bias: 0.05
    m_NormalBias: 0.4
    m_NearPlane: 0.2
  m_Cookie: {fileID: 0}
  m_DrawHalo: 0
  m_Flare: {fileID: 0}
  m_RenderMode: 0
  m_CullingMask:
    serializedVersion: 2
    m_Bits: 4294967295
  m_RenderingLayerMask: 1
  m_Lightmapping: 4
  m_LightShadowCasterMode: 0
  m_AreaSize: {x: 1, y: 1}
  m_BounceIntensity: 1
  m_ColorTemperature: 6570
  m_UseColorTemperature: 0
  m_ShadowRadius: 0
  m_ShadowAngle: 0
""")
    # The test objects (sphere, probe-target cube, light-direction arrow) are built at Play time by
    # EnvLightDemo from the lit material of the active pipeline, both referenced here (Standard for the
    # Built-in RP, URP Lit for URP): a scene that used the built-in Default-Material would render pink in URP.
    parts.append(game_object(500, "EnvLight", [501, 502, 503, 504, 505]))
    parts.append(transform(501, 500, (0, 0, 0), order=2))
    parts.append(mono(502, 500, MANAGER, [
        ("m_FrameSource", "{fileID: 503}"), ("m_Camera", "{fileID: 102}"),
        ("m_EstimatesPerSecond", "10"), ("m_ReadbackMaxSide", "256"),
        ("m_Method", "0"), ("m_ModelFile", ""), ("m_HorizontalFieldOfView", "60"), ("m_FieldOfViewFromSource", "1"),
        ("m_SmoothingHalfLife", "0.5"), ("m_HysteresisEnter", "0.04"), ("m_HysteresisExit", "0.01"), ("m_WorldProbe", "1"),
        ("m_ApplyAmbient", "1"), ("m_IntensityMultiplier", "1"), ("m_AuthoredBlend", "0"),
        ("m_MainLight", "{fileID: 202}"), ("m_TargetEstimatesPerSecond", "5"), ("m_TargetReadbackMaxSide", "128"),
        ("m_CropFieldOfView", "40"),
    ]))
    parts.append(mono(503, 500, WEBCAM, [
        ("m_DeviceName", ""), ("m_RequestedWidth", "640"), ("m_RequestedHeight", "480"), ("m_RequestedFps", "30"),
        ("m_CameraTransform", "{fileID: 101}"), ("m_FacesUser", "1"), ("m_ImageIsMirrored", "0"),
        ("m_RotationOffsetEuler", "{x: 0, y: 0, z: 0}"),
    ]))
    parts.append(mono(504, 500, DEMO, [
        ("m_Manager", "{fileID: 502}"), ("m_DegreesPerSecond", "20"), ("m_Offset", "{x: 0, y: -0.3, z: 1.5}"),
        ("m_BuiltInLitMaterial", material_ref(BUILTIN_MAT)), ("m_UniversalLitMaterial", material_ref(URP_MAT)),
    ]))
    parts.append(mono(505, 500, OVERLAY, [
        ("m_Manager", "{fileID: 502}"), ("m_Offset", "{x: -0.45, y: 0.25, z: 1.2}"), ("m_CharacterSize", "0.012"),
    ]))
    text = "".join(parts)
    with open(OUT, "w", newline="\n") as f:
        f.write(text)
    print("wrote", OUT)
    for rel, name, shader, color in ((BUILTIN_MAT, "EnvLightDemoBuiltInLit", STANDARD_SHADER, "_Color"),
                                     (URP_MAT, "EnvLightDemoUniversalLit", URP_LIT_SHADER, "_BaseColor")):
        with open(os.path.join(ROOT, rel), "w", newline="\n") as f:
            f.write(material(name, shader, color))
        print("wrote", os.path.join(ROOT, rel))


if __name__ == "__main__":
    main()
