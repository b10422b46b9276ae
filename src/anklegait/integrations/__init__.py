"""anklegait inside other stacks: the Open-Source Leg SDK (``opensourceleg``) and a web
browser (``liveview``, the live view of ``anklegait run --view``)."""
