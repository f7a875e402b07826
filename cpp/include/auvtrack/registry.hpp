#pragma once
/// @file registry.hpp
/// The one list of auvtrack's built-in controllers and trajectories. Everything that must know
/// them all is generated from here: the Python bindings (classes, the dispatch of simulate, the
/// batch and the scenario loop), auvtrack.controllers.ALL and its error messages, the typed
/// GoogleTest lists, tools/check_no_exceptions.sh and the fuzzer.
///
/// Adding a built-in controller: its header (satisfying controller.hpp's contract), its
/// #include below, one X(...) line in AUVTRACK_BUILTIN_CONTROLLERS, and its binding-parameter
/// description in bindings/controller_params.hpp. Adding a trajectory: the same in
/// AUVTRACK_BUILTIN_TRAJECTORIES (a `final` Trajectory<S> with a noexcept at()).

#include <cstddef>
#include <type_traits>
#include <variant>

#include "auvtrack/computed_torque_se3.hpp"
#include "auvtrack/controller.hpp"
#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pid_se3.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/sampled_trajectory.hpp"
#include "auvtrack/waypoints.hpp"

/// X(Class, key): the class template auvtrack::Class<S> and its short name (the paper's "1+",
/// ... as used by scenario files and the CLI). bindings/CMakeLists.txt reads these lines and
/// compiles one binding translation unit per controller, to keep them small.
#define AUVTRACK_BUILTIN_CONTROLLERS(X) \
  X(HierarchicalAdaptive, "1+")         \
  X(HierarchicalRise, "2+")             \
  X(EulerAdaptive, "1")                 \
  X(EulerRise, "2")                     \
  X(PidSE3, "pid")                      \
  X(ComputedTorqueSE3, "computed_torque")

/// X(Name, key, Template): the Python class name, the `type` of a scenario file's [trajectory]
/// table and the class template auvtrack::Template<S> (a final Trajectory<S>).
#define AUVTRACK_BUILTIN_TRAJECTORIES(X)      \
  X(Helix, "helix", Helix)                    \
  X(PitchLoop, "pitch_loop", PitchLoop)       \
  X(Waypoints, "waypoints", WaypointsDefault) \
  X(SampledTrajectory, "sampled", SampledTrajectoryDefault)

namespace auvtrack {

/// The Waypoints of the bindings and scenario files: up to kMaxWaypoints waypoints.
template <typename S>
using WaypointsDefault = Waypoints<S, kMaxWaypoints>;

/// The SampledTrajectory of the bindings and scenario files: up to
/// kMaxSampledTrajectorySamples samples.
template <typename S>
using SampledTrajectoryDefault = SampledTrajectory<S, kMaxSampledTrajectorySamples>;

/// A list of types.
template <class... Ts>
struct TypeList {
  static constexpr std::size_t size = sizeof...(Ts);
};

namespace registry {

/// One entry per built-in: `type<S>` is the class, `name` its C++ / Python class name, `key`
/// its short name.
#define AUVTRACK_REGISTRY_CONTROLLER_ENTRY(Class, Key) \
  struct Class {                                       \
    template <typename S>                              \
    using type = ::auvtrack::Class<S>;                 \
    static constexpr const char* name = #Class;        \
    static constexpr const char* key = Key;            \
  };
#define AUVTRACK_REGISTRY_TRAJECTORY_ENTRY(Name, Key, Template) \
  struct Name {                                                 \
    template <typename S>                                       \
    using type = ::auvtrack::Template<S>;                       \
    static constexpr const char* name = #Name;                  \
    static constexpr const char* key = Key;                     \
  };

namespace controllers {
AUVTRACK_BUILTIN_CONTROLLERS(AUVTRACK_REGISTRY_CONTROLLER_ENTRY)
}  // namespace controllers
namespace trajectories {
AUVTRACK_BUILTIN_TRAJECTORIES(AUVTRACK_REGISTRY_TRAJECTORY_ENTRY)
}  // namespace trajectories

namespace detail {
template <class List>
struct tail;
template <class First, class... Rest>
struct tail<TypeList<First, Rest...>> {
  using type = TypeList<Rest...>;
};
}  // namespace detail

#define AUVTRACK_REGISTRY_CONTROLLER_ITEM(Class, Key) , controllers::Class
#define AUVTRACK_REGISTRY_TRAJECTORY_ITEM(Name, Key, Template) , trajectories::Name
/// The entries of the built-in controllers and trajectories, in registry order.
using Controllers = typename detail::tail<
    TypeList<void AUVTRACK_BUILTIN_CONTROLLERS(AUVTRACK_REGISTRY_CONTROLLER_ITEM)>>::type;
using Trajectories = typename detail::tail<
    TypeList<void AUVTRACK_BUILTIN_TRAJECTORIES(AUVTRACK_REGISTRY_TRAJECTORY_ITEM)>>::type;

/// The classes of a list of entries for the scalar S: TypeList<Entry::type<S>...>.
template <class Entries, typename S>
struct classes;
template <typename S, class... E>
struct classes<TypeList<E...>, S> {
  using type = TypeList<typename E::template type<S>...>;
};
template <class Entries, typename S>
using classes_t = typename classes<Entries, S>::type;

/// Converts TypeList<Ts...> into Target<Ts...> (std::variant, ::testing::Types, ...).
template <class List, template <class...> class Target>
struct apply;
template <template <class...> class Target, class... Ts>
struct apply<TypeList<Ts...>, Target> {
  using type = Target<Ts...>;
};
template <class List, template <class...> class Target>
using apply_t = typename apply<List, Target>::type;

/// TypeList<A..., B...>.
template <class L1, class L2>
struct concat;
template <class... A, class... B>
struct concat<TypeList<A...>, TypeList<B...>> {
  using type = TypeList<A..., B...>;
};
template <class L1, class L2>
using concat_t = typename concat<L1, L2>::type;

/// Calls f(T{}) for each entry type T of a list (entries are empty structs).
template <class... Ts, class F>
constexpr void for_each(TypeList<Ts...>, F&& f) {
  (f(Ts{}), ...);
}

/// The built-in controller classes for S, e.g. for a typed test or a variant.
template <typename S>
using ControllerClasses = classes_t<Controllers, S>;
/// The built-in trajectory classes for S.
template <typename S>
using TrajectoryClasses = classes_t<Trajectories, S>;

namespace detail {
template <class List>
struct all_controllers;
template <class... C>
struct all_controllers<TypeList<C...>> : std::bool_constant<(is_controller_v<C> && ...)> {};
}  // namespace detail
static_assert(detail::all_controllers<ControllerClasses<double>>::value &&
                  detail::all_controllers<ControllerClasses<float>>::value,
              "every registered controller must satisfy the contract of controller.hpp");

}  // namespace registry
}  // namespace auvtrack
