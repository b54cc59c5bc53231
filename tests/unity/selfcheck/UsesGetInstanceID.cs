// Must NOT compile (tests/unity/run.sh requires CS0619): Object.GetInstanceID is error-obsolete from
// Unity 6000.5, and the stand-in marks every member that is error-obsolete in a supported Unity the same way.
using UnityEngine;

public class UsesGetInstanceID : MonoBehaviour
{
    public int Id() { return GetInstanceID(); }
}
