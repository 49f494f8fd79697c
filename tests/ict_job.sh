# Sourced by the export and viewer tests: write_ict_job SIZE writes job.json in the current folder,
# ICT-FaceKit's smile, jaw and inner brows onto identity000 (placed by ICP), driven by the Live
# Link style CSV (take.csv, copied beside it) at every third frame, maps SIZE texels.
# Expects $ict (the ict-facekit folder) and $src (the repository).
write_ict_job() {
  cp "$src/examples/take.csv" take.csv
  cat > job.json <<JSON
{
  "examples": {
    "neutral": "$ict/generic_neutral_mesh.obj",
    "landmarks": "$ict/vertex_indices.json",
    "expressions": {"mouthSmile_L": "$ict/mouthSmile_L.obj", "jawOpen": "$ict/jawOpen.obj",
                    "browInnerUp_L": "$ict/browInnerUp_L.obj",
                    "browInnerUp_R": "$ict/browInnerUp_R.obj"}
  },
  "target": {"mesh": "$ict/identity000.obj",
             "place_landmarks": {"reference": "$ict/generic_neutral_mesh.obj",
                                 "reference_landmarks": "$ict/vertex_indices.json"}},
  "sequence": {"curves": "take.csv", "name_map": "$src/templates/namemaps/arkit52-to-ict-facekit.json"},
  "frames": "1-100x3",
  "maps": {"size": $1},
  "output": {"folder": "run"}
}
JSON
}
