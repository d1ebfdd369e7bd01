"""The ROS 2 interfaces onsite uses and builds: Nav2's ``NavigateToPose`` (``nav2_msgs``, exactly
as Nav2 Kilted defines it), tf's ``TFMessage`` (``tf2_msgs``, as geometry2 defines it: Kilted's
wheels have no tf), vision_msgs' detections (its files in ``idl/vision_msgs``, unchanged) and
onsite's own ``onsite_msgs`` (a skill as a service or an action), each as
the package folder ``rosidl_generate_interfaces`` builds.

``nav2_msgs/action/NavigateToPose.action`` is Nav2's (github.com/ros-navigation/navigation2,
branch kilted, nav2_msgs 1.4.2), Copyright the Nav2 authors, licensed under the Apache License
2.0 (www.apache.org/licenses/LICENSE-2.0); it is copied unchanged: a definition identical to
Nav2's is what makes onsite's goals acceptable to a real Nav2 (Jazzy's has the same fields).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

NAVIGATE_TO_POSE = """\
#goal definition
geometry_msgs/PoseStamped pose
string behavior_tree
---
#result definition

# Error codes
# Note: The expected priority order of the errors should match the message order
uint16 NONE=0
uint16 UNKNOWN=9000
uint16 FAILED_TO_LOAD_BEHAVIOR_TREE=9001
uint16 TF_ERROR=9002
uint16 TIMEOUT=9003

uint16 error_code
string error_msg
---
#feedback definition
geometry_msgs/PoseStamped current_pose
builtin_interfaces/Duration navigation_time
builtin_interfaces/Duration estimated_time_remaining
int16 number_of_recoveries
float32 distance_remaining
"""
NAV2_LICENSE = """\
nav2_msgs/action/NavigateToPose.action is copied unchanged from Nav2
(https://github.com/ros-navigation/navigation2, branch kilted, nav2_msgs 1.4.2).
Copyright the Nav2 authors. Licensed under the Apache License, Version 2.0:
https://www.apache.org/licenses/LICENSE-2.0
"""
TF_MESSAGE = """\
geometry_msgs/TransformStamped[] transforms
"""
TF2_LICENSE = """\
tf2_msgs/msg/TFMessage.msg is copied unchanged from geometry2
(https://github.com/ros2/geometry2, tf2_msgs; the same text in every ROS 2 release).
Copyright Open Source Robotics Foundation and Willow Garage. Licensed under the
BSD 3-Clause License.
"""
SKILL_SRV = """\
# One skill of a robot: its argument (a place, an object) in; did it work and why not, out.
string argument
---
bool success
string message
"""
SKILL_ACTION = """\
# One skill of a robot as a goal: its argument in; did it work and why not as the result.
string argument
---
bool success
string message
---
float32 progress
"""
CMAKE = """\
cmake_minimum_required(VERSION 3.8)
project({name})
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
{finds}
rosidl_generate_interfaces(${{PROJECT_NAME}} {files}
  DEPENDENCIES {depends})
# The message wheels' exported targets name the include folders of the interpreter they were
# built with: those that do not exist here become this interpreter's and numpy's.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
get_property(imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(target IN LISTS imported)
  get_target_property(dirs ${{target}} INTERFACE_INCLUDE_DIRECTORIES)
  if(dirs)
    set(kept "")
    set(dropped FALSE)
    foreach(dir IN LISTS dirs)
      if(EXISTS "${{dir}}" OR dir MATCHES "^\\\\$<")
        list(APPEND kept "${{dir}}")
      else()
        set(dropped TRUE)
      endif()
    endforeach()
    if(dropped)
      list(APPEND kept ${{Python3_INCLUDE_DIRS}} ${{Python3_NumPy_INCLUDE_DIRS}})
      set_target_properties(${{target}} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${{kept}}")
    endif()
  endif()
endforeach()
ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""
PACKAGE_XML = """\
<?xml version="1.0"?>
<package format="3">
  <name>{name}</name>
  <version>{version}</version>
  <description>{description}</description>
  <maintainer email="maintainers@onsite.invalid">onsite</maintainer>
  <license>{license}</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
{depends}
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
"""


@dataclass(frozen=True)
class InterfacePackage:
    """One interface package: its files (path in the package -> text) and what it depends on."""

    name: str
    version: str
    description: str
    license: str
    files: dict[str, str]
    depends: tuple[str, ...]
    probe: str
    """The module and class whose import shows the package is installed."""

    def folder(self) -> dict[str, str]:
        """Every file of the package folder, by path: the interfaces, CMakeLists.txt, package.xml."""
        finds = "\n".join(f"find_package({d} REQUIRED)" for d in self.depends)
        idl = " ".join(f'"{p}"' for p in self.files if p.endswith((".msg", ".srv", ".action")))
        depends = "\n".join(f"  <depend>{d}</depend>" for d in self.depends)
        return {**self.files,
                "CMakeLists.txt": CMAKE.format(name=self.name, finds=finds, files=idl,
                                               depends=" ".join(self.depends)),
                "package.xml": PACKAGE_XML.format(name=self.name, version=self.version,
                                                  description=self.description, license=self.license,
                                                  depends=depends)}


NAV2_MSGS = InterfacePackage(
    "nav2_msgs", "1.4.2", "Nav2's NavigateToPose action, exactly as Nav2 Kilted defines it",
    "Apache-2.0", {"action/NavigateToPose.action": NAVIGATE_TO_POSE, "LICENSE": NAV2_LICENSE},
    ("builtin_interfaces", "geometry_msgs", "action_msgs"), "nav2_msgs.action:NavigateToPose")
IDL = Path(__file__).parent / "idl"


def shipped(package: str) -> dict[str, str]:
    """The files onsite ships of ``package`` (``idl/<package>``), by path in the package."""
    folder = IDL / package
    return {str(path.relative_to(folder)): path.read_text(encoding="utf-8")
            for path in sorted(folder.rglob("*")) if path.is_file()}


TF2_MSGS = InterfacePackage(
    "tf2_msgs", "0.39.1", "tf's TFMessage (the /tf and /tf_static topics), as geometry2 defines it",
    "BSD-3-Clause", {"msg/TFMessage.msg": TF_MESSAGE, "LICENSE": TF2_LICENSE},
    ("geometry_msgs",), "tf2_msgs.msg:TFMessage")
VISION_MSGS = InterfacePackage(
    "vision_msgs", "4.1.1", "vision_msgs' detection messages (Detection2DArray, Detection3DArray)",
    "Apache-2.0", shipped("vision_msgs"), ("std_msgs", "geometry_msgs"),
    "vision_msgs.msg:Detection3DArray")
ONSITE_MSGS = InterfacePackage(
    "onsite_msgs", "0.1.0", "onsite's skill service and action (a string argument; success, message)",
    "MIT", {"srv/Skill.srv": SKILL_SRV, "action/Skill.action": SKILL_ACTION},
    ("action_msgs",), "onsite_msgs.srv:Skill")
PACKAGES = (NAV2_MSGS, TF2_MSGS, VISION_MSGS, ONSITE_MSGS)
