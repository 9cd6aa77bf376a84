target_sources(cbpgo PRIVATE
  atomic_file.cc
  json_writer.cc
  pose_graph_reader.cc
  pose_graph_writer.cc
)
