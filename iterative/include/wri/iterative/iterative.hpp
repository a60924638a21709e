#pragma once
/// \file iterative.hpp
/// The iterative module in one include: IterativeSolver (solver.hpp), the excitation kinds
/// (excitation.hpp) and sweeps with branch labels and summaries (sweep.hpp).

#include "wri/iterative/excitation.hpp"
#include "wri/iterative/solver.hpp"
#include "wri/iterative/sweep.hpp"
