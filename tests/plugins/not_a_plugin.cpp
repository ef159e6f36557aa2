// A shared library that is no FlowCalib plugin.
extern "C" int not_a_plugin_answer() { return 42; }
