"""What the engineer reads, from datasets only: aggregation, strength, findings, the laboratory
reference, snapshot geometry. Never imports the engine or the protocol."""
