#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {

const KindRegistry& BuiltinKinds() {
  // Never destroyed (like every function-local static on the request path): a server thread
  // still answering while the process exits must not find it freed.
  static const KindRegistry& registry = *new KindRegistry([] {
    KindRegistry r;
    // One line per kind.
    r.Add(MakePolyFitKind());
    r.Add(MakeBoomStaticsKind());
    r.Add(MakeTensionSweepKind());
    r.Add(MakeMotorRunKind());
    r.Add(MakeNnFkKind());
    r.Add(MakeFkPolyKind());
    r.Add(MakeAssumedModesKind());
    r.Add(MakePrototypeCompareKind());
    r.Add(MakeMissionCheckKind());
    r.Add(MakeDesignSearchKind());
    return r;
  }());
  return registry;
}

}  // namespace cablessail::jobs
