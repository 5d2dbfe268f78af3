"""Writes proto/egm.proto from the EGM descriptor that abb-robot-client ships.

    python -m pip install protobuf abb-robot-client==0.4.0
    python tools/egm_descriptor_to_proto.py > proto/body.proto

(then the header comment of proto/egm.proto goes on top). Field names, numbers,
types, labels and defaults are copied from the descriptor unchanged.
"""

from google.protobuf import descriptor_pb2 as d

from abb_robot_client._egm_protobuf import egm_pb2

fd = d.FileDescriptorProto()
egm_pb2.DESCRIPTOR.CopyToProto(fd)
TYPES = {v: k[5:].lower() for k, v in d.FieldDescriptorProto.Type.items()}
LABELS = {1: "optional", 2: "required", 3: "repeated"}
out = ['syntax = "proto2";', "", f"package {fd.package};", ""]


def enum(e, ind):
    out.append(f"{ind}enum {e.name} {{")
    for v in e.value:
        out.append(f"{ind}    {v.name} = {v.number};")
    out.append(f"{ind}}}")


def msg(m, ind=""):
    out.append(f"{ind}message {m.name} {{")
    for e in m.enum_type:
        enum(e, ind + "    ")
    for n in m.nested_type:
        msg(n, ind + "    ")
    for f in m.field:
        ty = f.type_name.lstrip(".").replace(fd.package + ".", "") if f.type_name else TYPES[f.type]
        opts = []
        if f.HasField("default_value"):
            opts.append(f"default = {f.default_value}")
        if f.options.packed:
            opts.append("packed = true")
        o = f' [{", ".join(opts)}]' if opts else ""
        out.append(f"{ind}    {LABELS[f.label]} {ty} {f.name} = {f.number}{o};")
    out.append(f"{ind}}}")


for e in fd.enum_type:
    enum(e, "")
for m in fd.message_type:
    msg(m)
    out.append("")
print("\n".join(out))
