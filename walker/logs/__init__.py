"""Run records as MCAP: schemas, the Foxglove scene, the writer, the reader and the episode log."""
