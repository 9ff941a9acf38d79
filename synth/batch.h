// btf-synth batch: many scenes into one folder, resumable, several at once, or one task of a
// scheduler's job array (README, "Batch synthesis and Slurm").
//
//   btf-synth batch SCENE.json... [--list FILE] -o DIR [--jobs N] [--split N] [--task I/N]
//
// Each scene NAME (its file's stem) gives DIR/NAME.btf.exr and DIR/NAME.stats.json. A package
// that reads back valid with the scene's content hash (synth/content_hash.h) is skipped;
// anything else is redone. --jobs N runs N scenes at once, the threads (--threads, default
// the CPUs Slurm gave the job, else all cores) shared evenly between them; outputs do not
// depend on either. --split N traces
// each scene as N view slices into DIR/parts/NAME.part-I-of-N.exr and merges them (the parts
// go once the package is written; their .stats.json stay). With a task index (--task I/N, SLURM_ARRAY_TASK_ID or
// JOB_COMPLETION_INDEX: synth/task.h) the process does only its items (scenes, or scene
// slices with --split: item s N + i is slice i of scene s) and writes no package from slices:
// a later run without a task merges them. A failed scene is one line on stderr and the rest go
// on; DIR/batch.json (a task: DIR/batch.task-I.json) lists every item: done, skipped or
// failed with the error, seconds, rays and package bytes. Exit status 0 when nothing failed,
// 1 otherwise, 2 for a malformed command line. Temporaries an earlier, killed run of the same
// items left behind are removed first.
#pragma once

namespace btf {

// argv[0] is "batch".
int runBatch(int argc, char** argv);

}  // namespace btf
