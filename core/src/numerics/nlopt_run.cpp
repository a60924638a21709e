#include "wri/core/numerics/nlopt_run.hpp"

#include <cmath>
#include <limits>
#include <new>
#include <stdexcept>

#include <nlopt.hpp>

namespace wri::numerics {

std::string_view to_string(NloptStatus s) noexcept {
  switch (s) {
    case NloptStatus::Success: return "success";
    case NloptStatus::StopvalReached: return "stopval_reached";
    case NloptStatus::FtolReached: return "ftol_reached";
    case NloptStatus::XtolReached: return "xtol_reached";
    case NloptStatus::MaxevalReached: return "maxeval_reached";
    case NloptStatus::MaxtimeReached: return "maxtime_reached";
    case NloptStatus::Failure: return "failure";
    case NloptStatus::InvalidArgs: return "invalid_args";
    case NloptStatus::OutOfMemory: return "out_of_memory";
    case NloptStatus::RoundoffLimited: return "roundoff_limited";
    case NloptStatus::ForcedStop: return "forced_stop";
    case NloptStatus::Unknown: return "unknown";
  }
  return "unknown";
}

NloptStatus nlopt_status(int code) noexcept {
  switch (code) {
    case NLOPT_SUCCESS: return NloptStatus::Success;
    case NLOPT_STOPVAL_REACHED: return NloptStatus::StopvalReached;
    case NLOPT_FTOL_REACHED: return NloptStatus::FtolReached;
    case NLOPT_XTOL_REACHED: return NloptStatus::XtolReached;
    case NLOPT_MAXEVAL_REACHED: return NloptStatus::MaxevalReached;
    case NLOPT_MAXTIME_REACHED: return NloptStatus::MaxtimeReached;
    case NLOPT_FAILURE: return NloptStatus::Failure;
    case NLOPT_INVALID_ARGS: return NloptStatus::InvalidArgs;
    case NLOPT_OUT_OF_MEMORY: return NloptStatus::OutOfMemory;
    case NLOPT_ROUNDOFF_LIMITED: return NloptStatus::RoundoffLimited;
    case NLOPT_FORCED_STOP: return NloptStatus::ForcedStop;
    default: return NloptStatus::Unknown;
  }
}

std::string NloptOutcome::text() const {
  std::string t(to_string(status));
  if (!message.empty() &&
      (status == NloptStatus::Failure || status == NloptStatus::InvalidArgs || status == NloptStatus::OutOfMemory))
    t += ": " + message;
  return t;
}

NloptOutcome run_nlopt(nlopt::opt& opt, std::vector<double>& x) noexcept {
  NloptOutcome r;
  const auto failed = [&r](int code, const char* what) {
    r.code = code;
    r.status = nlopt_status(code);
    r.value = std::numeric_limits<double>::quiet_NaN();
    r.message = what ? what : "";
  };
  try {
    double f = 0.0;
    const nlopt::result code = opt.optimize(x, f);
    r.code = static_cast<int>(code);
    r.status = nlopt_status(r.code);
    r.value = f;
  } catch (const nlopt::roundoff_limited& e) {
    failed(NLOPT_ROUNDOFF_LIMITED, e.what());
  } catch (const nlopt::forced_stop& e) {
    failed(NLOPT_FORCED_STOP, e.what());
  } catch (const std::invalid_argument& e) {
    failed(NLOPT_INVALID_ARGS, e.what());
  } catch (const std::bad_alloc& e) {
    failed(NLOPT_OUT_OF_MEMORY, e.what());
  } catch (const std::exception& e) {  // std::runtime_error for NLOPT_FAILURE, and anything else
    failed(NLOPT_FAILURE, e.what());
  } catch (...) {
    failed(NLOPT_FAILURE, "unknown exception");
  }
  return r;
}

}  // namespace wri::numerics
