// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Kill points for the fault tests (tests/integration/fault_test.cc). What a
// SIGKILL leaves on disk changes only where aat writes: every result file
// goes through WriteFileAtomically (core/atomic_file.h) and every workspace
// database change through a Database::Transaction. Both call FaultPoint just
// before the step that makes the write visible (the rename, the COMMIT), so
// a kill at the N-th fault point reproduces, deterministically, every state a
// kill at any instant of a run can leave: one with the N-1 writes before it
// complete, the N-th one's temporary file or open transaction present, and
// nothing after it.
//
// Two environment variables switch it on (both unset: FaultPoint does
// nothing but read a flag):
//   AAT_FAULT_TRACE=FILE  each fault point appends "N<TAB>stage<TAB>what"
//                         to FILE (N counts from 1 in the process).
//   AAT_KILL_AT=N         the process sends itself SIGKILL at its N-th
//                         fault point (after tracing it).
// And one for the workers of a distributed run (core/distributed.h), which
// write nothing:
//   AAT_KILL_WORKER_AT=N  a worker sends itself SIGKILL when it receives its
//                         N-th item (WorkerItemFaultPoint).

#include <string_view>

namespace aat {

// The label of the fault points that follow (the stage of `aat run`).
void SetFaultStage(std::string_view stage);

// A point where a write becomes visible; `what` names the file or table,
// `action` (traced after it, space-separated) the step. Two arguments so that
// a caller builds no string while fault injection is off. Thread-safe; the
// points are counted in the order they are reached.
void FaultPoint(std::string_view what, std::string_view action = {});

// A worker's receipt of an item (AAT_KILL_WORKER_AT).
void WorkerItemFaultPoint();

}  // namespace aat
