// `spotsim render`: PNG frames of a trace (results/SCHEMA.md "Trace files"), drawn offscreen by
// spot::render. The work is spot::trace::RenderTraceFrames (bench/trace); this is its CLI11 front.
#pragma once

namespace CLI {
class App;
}

namespace spot::cli {

// Register the `render` subcommand on `app`:
//   spotsim render --trace FILE (--at T | --every S) [--view top|chase|both]
//                  [--width W --height H] [--supersample K] --out DIR
//   spotsim render --trace FILE --clip OUT.gif [--from T0 --to T1 | --last S] [--fps N]
//                  [--view top|chase] [--size WxH]          (animated GIF, 480x360 by default)
// When it is chosen, app.parse() runs it and stores its exit code in *exit_code (0 done, 2 bad
// input with "spotsim: error: ..." or "FILE:LINE:COL: error: ..." on stderr, 1 internal failure).
// Returns the subcommand (test ->parsed() after parsing). Never throws out of the callback.
CLI::App* AddRenderCommand(CLI::App& app, int* exit_code);

}  // namespace spot::cli
