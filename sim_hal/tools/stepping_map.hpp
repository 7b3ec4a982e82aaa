// `stride-sim stepping-map`: the decision map of COMAN's stepping strategy (Moro et al., Fig. 3)
// for one stance and penalty delta, drawn to a PNG.
#pragma once

// argv[1] is "stepping-map". Exit status 0 written, 2 bad usage or config, 1 other failure.
int stepping_map_main(int argc, char** argv);
