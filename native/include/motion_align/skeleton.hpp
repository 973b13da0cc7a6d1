// Joint correspondence across rigs: the canonical body joints and the mapping of a skeleton
// onto them.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "motion_align/motion.hpp"

namespace motion_align {

/// The canonical body joints that skeletons of different rigs are mapped onto, 21 in this order:
/// "hips", "spine", "chest", "neck", "head", then for each side (".L", then ".R") "shoulder",
/// "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "toe". Each stands for the head
/// (start) of that bone: shoulder.L is the inner end of the left clavicle, upper_arm.L the
/// shoulder joint, forearm.L the elbow, hand.L the wrist, thigh.L the hip joint, shin.L the knee,
/// foot.L the ankle, toe.L the ball of the foot; spine is the middle of the back, chest the
/// point the arms hang from, neck the base of the neck, head the base of the skull.
const std::vector<std::string>& canonical_joints();
/// Parent of each canonical joint in canonical_joints() order (-1 for hips).
const std::vector<int>& canonical_parents();

/// How a canonical joint was found by map_joints().
enum class MapSource {
  None,       ///< not found.
  Name,       ///< from the joint's name.
  Hierarchy,  ///< from the names of other joints and the hierarchy (e.g. chest = where the
              ///< clavicles meet, hips = where the thighs meet).
  Topology,   ///< from the hierarchy and the mean pose alone (names said too little).
  Override,   ///< given by the caller.
  Markers,    ///< from an optical marker set's labels (LASI, LKNE, C7 ...), see map_joints().
};
const char* map_source_name(MapSource source);

/// Correspondence of one skeleton's joints with canonical_joints().
struct JointMap {
  std::vector<int> joint;         ///< 21: index into the motion's joints, or -1 when unmapped.
  std::vector<MapSource> source;  ///< 21: how each was found.
  /// 21: the joints whose mean position stands for the canonical joint (a marker cluster: the
  /// pelvis from its ASIS and PSIS markers, a wrist between its two markers; a joint listed
  /// twice counts twice), or empty where `joint` alone does; joint[c] is then the first of them.
  /// May be empty altogether (no centres).
  std::vector<std::vector<int>> centre;
  /// "names" when names identified the limbs, "topology" when the hierarchy and the mean pose
  /// did because names said too little, "none" when neither could.
  std::string method = "none";
  /// Topology only: left and right could not be told apart (no toes, no travel): a guess.
  bool sides_guessed = false;
  int mapped() const;  ///< number of canonical joints found.
};

/// (canonical joint, joint name) pairs that replace what map_joints() finds (source Override; a
/// pair naming the joint already found confirms it and keeps its source); an empty joint name
/// unmaps the canonical joint; names joined by '+' ("LASI+RASI+SACR") make it their centre.
using JointMapOverrides = std::vector<std::pair<std::string, std::string>>;

/// Maps a skeleton's joints onto canonical_joints().
///
/// Names first: any "prefix:" (Mixamo) or Rigify "DEF-"/"ORG-" prefix is dropped (DEF- preferred,
/// MCH- bones ignored), the side is read from .L/_L/Left/left_/l_/ ...Left (Kinect), and the
/// body part from the families CMU (LeftUpLeg, LeftForeArm; or LeftHip, LeftElbow with
/// LeftCollar), Mixamo, Rigify (thigh.L, upper_arm.L, forearm.L), Bandai (UpperLeg_L,
/// LowerArm_L) and RMoCap / Kinect (LeftThigh, LeftForearm; ShoulderLeft, ElbowLeft). Names of
/// joints (Shoulder, Elbow, Wrist, Hip, Knee, Ankle) and of bones (Clavicle, Arm, ForeArm, Hand,
/// UpLeg, Leg, Foot, Toe) are told apart by what else the side has: with a collar or clavicle,
/// "shoulder" is the upper arm; with an ankle, "foot" is the toe; "wrist" beats "hand". The trunk
/// uses the hierarchy where motion.parents is known: chest = lowest common ancestor of the
/// shoulders (or upper arms), hips = named hips / pelvis, else that of the thighs, spine = the
/// joint between them nearest their midpoint, neck and head = named, else the chain above chest.
/// When names find fewer than 8 of the 16 limb joints, an optical marker set's labels are read
/// (after any "Subject:" prefix, case, '.', '_' and '-' dropped; L / R or Left / Right first):
/// Vicon Plug-in Gait (LASI, LPSI or SACR, LTHI, LKNE, LANK, LHEE, LTOE, LSHO, LELB, LWRA /
/// LWRB, LFHD ... C7, CLAV, STRN, T10), Helen Hayes (L.ASIS, V.Sacral or VSAC, L.Knee, L.TO,
/// THEA / FHEA / RHEA), the CAST and ISB clusters (LIAS, LIPS, LFLE / LFME, LFAL / LTAM, LFM1 /
/// LFM5, LSAE, LHLE / LHME, LUSP / LRSP) and Motion Analysis's (R.Shoulder, R.Elbow, R.Wrist):
/// the hips are the centre of the ASIS and PSIS markers (or the sacrum), each joint its marker or
/// the centre of the markers on either side of it (source Markers, method "markers"). When
/// neither finds 8 limb joints and parents are known, the topology is used instead: legs = the
/// two lowest branches, spine = the path to the highest leaf, arms = the two longest other
/// branches off it, each limb's joints chosen by its two longest segments, and left / right from
/// the feet's pointing (or the travel) direction.
/// `overrides` are applied last; std::invalid_argument names an unknown canonical joint or joint.
JointMap map_joints(const Motion& motion, const JointMapOverrides& overrides = {});

/// The motion on its mapped canonical joints only, in canonical order, named canonically, with
/// canonical parents (nearest mapped canonical ancestor); a centre's position is the mean of its
/// joints'. Frames and fps unchanged.
Motion canonical_motion(const Motion& motion, const JointMap& map);

/// The position of canonical joint `canonical` (an index into canonical_joints()) at `frame`:
/// its joint's, or the mean of its centre's joints. Requires it mapped.
Eigen::Vector3d mapped_position(const Motion& motion, const JointMap& map, int canonical,
                                int frame);

}  // namespace motion_align
