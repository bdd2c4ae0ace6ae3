// Exit codes of the failure contract (DESIGN §8).
#include "common/errors.h"

namespace areq {

int exit_code_for(const std::exception& e) {
  if (dynamic_cast<const StoppedBySignal*>(&e)) return kExitStopped;
  if (dynamic_cast<const DivergedError*>(&e)) return kExitDiverged;
  if (dynamic_cast<const IoError*>(&e)) return kExitIoFailure;
  return kExitBadInput;
}

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  const size_t raised = line.find("Exception raised from");
  if (raised != std::string::npos) line = line.substr(0, raised);
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
  return line;
}

}  // namespace areq
