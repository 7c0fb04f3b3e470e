// The subcommands of the procsdf command.
#pragma once

namespace procsdf::cli {

int render_command(int argc, char** argv);   // procsdf render SCENE -o OUT.png [...]
int view_command(int argc, char** argv);     // procsdf view SCENE: the interactive window
int devices_command(int argc, char** argv);  // procsdf devices
int nodes_command(int argc, char** argv);    // procsdf nodes: the node and material table

}  // namespace procsdf::cli
