target_sources(cbpgo PRIVATE
  atomic_file.cc
  edge_report.cc
  json_writer.cc
  pose_graph_reader.cc
  pose_graph_writer.cc
)
