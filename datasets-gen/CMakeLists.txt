# datasets-gen
