// spot_echo_planner: the least a process planner can do (keep flying, every cycle), for measuring
// the protocol's own cost (bench/micro/process_bench.cpp). `--cloud` asks for the point cloud.
// It reads each whole request line, so the measured time includes moving the request across.
#include <cstring>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  const bool cloud = argc > 1 && std::strcmp(argv[1], "--cloud") == 0;
  std::ios::sync_with_stdio(false);
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.find("\"type\":\"hello\"") != std::string::npos) {
      std::cout << R"({"type":"hello","protocol":1,"name":"echo","wants_cloud":)" << (cloud ? "true" : "false") << "}\n";
    } else if (line.find("\"type\":\"bye\"") != std::string::npos) {
      return 0;
    } else {
      std::cout << R"({"type":"plan","status":"keep"})" << "\n";
    }
    std::cout.flush();
  }
  return 0;
}
