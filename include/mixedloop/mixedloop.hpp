#pragma once
// The core of mixedloop: the header-only, Eigen-only API (the per-step path). The file I/O (run
// configurations, URDF, step tables, the run loop) is <mixedloop/io.hpp>, in mixedloop::io.

#include <mixedloop/actuation.hpp>
#include <mixedloop/analysis.hpp>
#include <mixedloop/assembly.hpp>
#include <mixedloop/data.hpp>
#include <mixedloop/dynamics.hpp>
#include <mixedloop/errors.hpp>
#include <mixedloop/jacobians.hpp>
#include <mixedloop/kinematics.hpp>
#include <mixedloop/loop_closure.hpp>
#include <mixedloop/mobility.hpp>
#include <mixedloop/model.hpp>
#include <mixedloop/model_builder.hpp>
#include <mixedloop/motion.hpp>
#include <mixedloop/pivoted_qr.hpp>
#include <mixedloop/placement.hpp>
#include <mixedloop/spatial.hpp>
#include <mixedloop/topology.hpp>
#include <mixedloop/version.hpp>
