// Motion transfer between rigs: a take of one skeleton performed by another (docs/methods.md,
// "Motion transfer"): every mapped limb takes the take's direction in the world and its twist,
// the bones between mapped joints turn with their chain, head, hands and feet take the take's
// own orientation; the hips' height and travel scale by the leg length ratio; feet in contact
// stay where they were planted (Kovar, Schreiner and Gleicher's footskate cleanup, an analytic
// two-bone leg IK). Conventions: DESIGN.md section 8 and docs/architecture.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "motion_align/matrix.hpp"
#include "motion_align/motion.hpp"
#include "motion_align/skeleton.hpp"

namespace motion_align {

/// A skeleton at rest, for motion transfer: N joints, Z up, in the skeleton's own units (any:
/// cm, inches, metres; every size ratio is a ratio of leg lengths). A joint's rotation turns
/// its children's offsets (a BVH joint; the head of a Blender bone, whose tail is then a child
/// joint or its `directions` entry).
struct TransferSkeleton {
  std::vector<std::string> names;  ///< N joint names (map_joints() reads them).
  std::vector<int> parents;        ///< N: parent joint, -1 for a root; parents precede children.
  RowMatrix rest;                  ///< N x 3 rest positions.
  /// N x 3, optional (empty: towards the mean of the joint's children, zero for a leaf): the
  /// direction a joint's own bone points at rest (a Blender bone's head to tail), which the
  /// orientation of a hand, a foot or the head is read against.
  RowMatrix directions;
  int joints() const { return static_cast<int>(names.size()); }
};

/// A take: a skeleton and, at each of F frames, every joint's position and its rotation in the
/// world relative to the rest pose (the rotation carrying the rest offsets of its children onto
/// their posed offsets: a BVH joint's world rotation; a Blender bone's pose matrix times its rest
/// matrix's inverse).
struct TransferTake {
  TransferSkeleton skeleton;
  Positions positions;  ///< F x 3N, in the skeleton's units.
  RowMatrix rotations;  ///< F x 4N unit quaternions (w, x, y, z).
  double fps = 30.0;
};

/// What happens to feet in contact.
enum class FeetMode {
  Planted,  ///< "planted": each contact's foot stays where it was planted (leg IK, blended).
  Free,     ///< "free": the limbs' directions only; feet go where they go.
};
/// How the hips travel.
enum class RootMode {
  Scaled,  ///< "scaled": height and travel scale by the leg length ratio (the character's size).
  /// "source": the height scales, the travel keeps the take's distance in metres (each
  /// skeleton's unit read from its leg length: metres, centimetres, millimetres, inches, CMU's
  /// 1/0.45 inch), so a small character covers the performer's ground.
  Source,
  InPlace,  ///< "in_place": the height scales, no travel (the first frame's place held).
};
const char* feet_mode_name(FeetMode mode);
FeetMode parse_feet_mode(const std::string& name);  ///< std::invalid_argument if unknown.
const char* root_mode_name(RootMode mode);
RootMode parse_root_mode(const std::string& name);  ///< std::invalid_argument if unknown.

/// When a foot is in contact (DESIGN.md section 8).
struct ContactOptions {
  /// A foot joint (the toe where the skeleton has one, else the ankle) within this many leg
  /// lengths above its low level (its 2nd-percentile height over the take)...
  double height = 0.06;
  /// ... and slower than this many leg lengths per second (central differences) ...
  double speed = 0.6;
  /// ... for at least this many frames in a row, is in contact, and stays in contact until it
  /// rises or moves faster than `release` times those limits (hysteresis: a foot near the
  /// limits does not flicker in and out).
  int frames = 2;
  double release = 1.5;
  /// Two contacts of a foot at most this many seconds apart, the foot staying within the
  /// height band in between, are one (a foot flickering about the thresholds is still on the
  /// ground); 0: none merged.
  double gap = 0.05;
  bool IsValid(std::string* error) const;
};

/// One contact: a foot (0 left, 1 right) on the ground from frame `first` to `last`.
struct Contact {
  int foot = 0;
  int first = 0;
  int last = 0;
};

/// The contacts of one foot joint's track (F x 3, any units) given the leg length in those units
/// and the frame rate, in frame order. `low`: the foot's low level (NaN: its 2nd-percentile
/// height over the track; a result measured against its take passes the take's, scaled).
/// std::invalid_argument for bad sizes or values.
std::vector<Contact> foot_contacts(const RowMatrix& track, double leg, double fps, int foot,
                                   const ContactOptions& options = {},
                                   double low = std::numeric_limits<double>::quiet_NaN());
/// The low level foot_contacts() reads a track's contacts against: its 2nd-percentile height.
double foot_low_level(const RowMatrix& track);

/// The leg length of a skeleton's mapped legs: thigh to shin plus shin to foot (hip, knee,
/// ankle), averaged over both sides (the mapped ones) and over the frames of `positions` (F x 3N;
/// one frame for a rest pose). std::invalid_argument when no leg is mapped.
double leg_length(const Positions& positions, int joints, const JointMap& map);

/// The length unit of a skeleton in metres, read from its leg length `leg` (leg_length(), in
/// its units): metres, centimetres, millimetres, inches or CMU's 1/0.45 inch, whichever makes
/// the leg closest to an adult's (0.85 m). std::invalid_argument for a leg <= 0 or not finite.
double unit_in_metres(double leg);

/// Options of transfer().
struct TransferOptions {
  FeetMode feet = FeetMode::Planted;
  RootMode root = RootMode::Scaled;
  ContactOptions contacts;
  /// Seconds over which a planted foot's offset from where the legs put it fades out after a
  /// contact (Kovar et al.'s blend), >= 0.
  double blend = 0.1;
  /// Overrides of map_joints() on each side (JointMapOverrides).
  JointMapOverrides take_map;
  JointMapOverrides rig_map;
  bool IsValid(std::string* error) const;
};

/// What transfer() did.
struct TransferResult {
  /// F x 3B: the rig's joints per frame (its units, its space).
  Positions positions;
  /// F x 4B: each rig joint's rotation in the world relative to its rest pose (as
  /// TransferTake::rotations), from which pose_from_rotations() makes a rig's channels.
  RowMatrix rotations;
  JointMap take_map, rig_map;  ///< how each side's joints were mapped onto the body joints.
  /// The rig's joint each rig joint took its rotation from on the take (-1: it follows its
  /// parent; the root above the hips: its rest), and how: "limb", "chain", "orientation",
  /// "name" (fingers and other joints named alike), "parent" or "rest".
  std::vector<int> source;
  std::vector<std::string> how;
  double scale = 1.0;  ///< leg length ratio, rig over take.
  /// Scale of the hips' travel (scale for "scaled"; the unit ratio for "source"; 0 in place).
  double travel_scale = 1.0;
  double take_leg = 0.0, rig_leg = 0.0;  ///< leg lengths, each in its skeleton's units.
  /// The take's ground: its own z = 0 when its lowest foot joints (toes, else ankles) are in
  /// contact within a quarter of a leg of it (lowered to their low level where they dip under
  /// it), else their contact level less a person's toe or ankle height (the take placed by its
  /// feet in contact).
  double take_ground = 0.0;
  double heading = 0.0;           ///< radians about +Z from the take's rest facing to the rig's.
  std::vector<Contact> contacts;  ///< the take's contacts (the foot joints' of the take)
  int take_foot[2] = {-1, -1};    ///< the take's contact joint per foot (toe, else ankle)
  int rig_foot[2] = {-1, -1};     ///< the rig's (toe, else ankle)
  int rig_ankle[2] = {-1, -1};    ///< the rig's ankle (foot) joint per side
  /// Frames where a planted foot could not be reached (the leg straight: the target too far).
  int unreachable = 0;
};

/// Transfers `take` onto `rig` (docs/methods.md, "Motion transfer"). Both skeletons are mapped
/// onto the canonical body joints (map_joints(), with the overrides); the legs (thigh, shin,
/// foot on at least one side) and the hips must be mapped on both, else std::invalid_argument
/// names what is missing on which side. Zero-length segments (coincident joints, CMU's chest,
/// neck and collars) take their rotation without a direction. Rest poses may differ (T, A, star
/// pose, another facing): each limb's correspondence is the smallest turn between its rest
/// directions after the facings are matched.
TransferResult transfer(const TransferTake& take, const TransferSkeleton& rig,
                        const TransferOptions& options = {});

}  // namespace motion_align
