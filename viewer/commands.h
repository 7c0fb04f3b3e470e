// The subcommands of the procsdf command.
#pragma once

namespace procsdf::cli {

int render_command(int argc, char** argv);   // procsdf render SCENE -o OUT.png [...]
int view_command(int argc, char** argv);     // procsdf view SCENE: the interactive window
int devices_command(int argc, char** argv);  // procsdf devices
int nodes_command(int argc, char** argv);    // procsdf nodes: the node and material table
int schema_command(int argc, char** argv);   // procsdf schema: the scene file's JSON Schema
int bench_command(int argc, char** argv);    // procsdf bench: run time against error
int merge_command(int argc, char** argv);    // procsdf merge -o FULL.png PARTS...: assemble parts

int convert_command(int argc, char** argv);  // procsdf convert IN.procsdf -o OUT.json
int check_command(int argc, char** argv);    // procsdf check FILE.glsl: test a custom primitive

}  // namespace procsdf::cli
