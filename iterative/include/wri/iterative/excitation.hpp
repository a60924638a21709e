#pragma once
/// \file excitation.hpp
/// The iterative solver's excitation is the one every solver shares (wri/core/excitation.hpp).

#include "wri/core/excitation.hpp"

namespace wri::iterative {

using wri::Excitation;
using wri::ExcitationKind;
using wri::to_string;

}  // namespace wri::iterative
