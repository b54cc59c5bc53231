// Must NOT compile under tests/unity/run.sh's flags: `tag` hides UnityEngine.Component.tag (CS0108),
// which Unity's compiler reports too. run.sh requires this failure, proving the stand-in declares
// the inherited members a package class could hide by accident (issue #14: EnvLightProbeTarget.tag).
using UnityEngine;

public class HidesComponentTag : MonoBehaviour
{
    internal int tag { get { return 1; } }
}
