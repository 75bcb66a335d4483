#pragma once
// The whole public API of mixedloop.

#include <mixedloop/analysis.hpp>
#include <mixedloop/data.hpp>
#include <mixedloop/dynamics.hpp>
#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>
#include <mixedloop/kinematics.hpp>
#include <mixedloop/loop_closure.hpp>
#include <mixedloop/pivoted_qr.hpp>
#include <mixedloop/model.hpp>
#include <mixedloop/model_builder.hpp>
#include <mixedloop/motion.hpp>
#include <mixedloop/spatial.hpp>
#include <mixedloop/tables.hpp>
#include <mixedloop/version.hpp>
