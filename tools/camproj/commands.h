// The subcommands of the camproj tool. Each gets the arguments after its name, prints its
// own --help, and returns an exit code or throws cli::UsageError / cli::Failure.
#pragma once

int cmd_info(int argc, char **argv);
int cmd_undistort(int argc, char **argv);
int cmd_project(int argc, char **argv);
int cmd_colorize(int argc, char **argv);
int cmd_cloud(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_inspect(int argc, char **argv);
int cmd_bench(int argc, char **argv);
