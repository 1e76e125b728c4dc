"""/v1/designs: the design library, a design, its mesh and its picture."""
from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response

from core.states import DesignStatus

from ..db import repository as repo
from ..db.tables import DesignRow
from ..errors import NotFoundError
from .deps import DesignId, SessionDep, get_or_404
from .schemas import DesignDetail, DesignPage, ErrorOut

router = APIRouter(prefix="/v1/designs", tags=["designs"])

SortKey = Literal["id", "-id", "mass_limit_kg", "-mass_limit_kg", "depth_m", "-depth_m",
                  "survey_rate_m2s", "-survey_rate_m2s", "mass_kg", "-mass_kg"]
_errors = {404: {"model": ErrorOut}, 422: {"model": ErrorOut}}


def _range(description: str):
    return Query(ge=0, le=1e12, allow_inf_nan=False, description=description)


_by_id = {"design_id": "$response.body#/items/0/id"}


@router.get("", operation_id="list_designs", response_model=DesignPage, responses={
                200: {"description": "a page of designs", "links": {
                    "GetDesign": {"operationId": "get_design", "parameters": _by_id},
                    "GetMesh": {"operationId": "get_mesh", "parameters": _by_id},
                    "GetImage": {"operationId": "get_image", "parameters": _by_id}}},
                422: {"model": ErrorOut}},
            summary="Query the library by mass limit, depth rating and survey rate")
def list_designs(
    session: SessionDep,
    mass_min: Annotated[float | None, _range("mass limit ≥ (kg)")] = None,
    mass_max: Annotated[float | None, _range("mass limit ≤ (kg)")] = None,
    depth_min: Annotated[float | None, _range("depth rating ≥ (m)")] = None,
    depth_max: Annotated[float | None, _range("depth rating ≤ (m)")] = None,
    rate_min: Annotated[float | None, _range("survey rate ≥ (m²/s)")] = None,
    rate_max: Annotated[float | None, _range("survey rate ≤ (m²/s)")] = None,
    status: Annotated[DesignStatus, Query(description="design status")] = DesignStatus.succeeded,
    sort: Annotated[SortKey, Query(description="field; a leading '-' sorts descending")] = "id",
    offset: Annotated[int, Query(ge=0, le=10**9)] = 0,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> dict:
    items, total = repo.query_designs(
        session, mass_min=mass_min, mass_max=mass_max, depth_min=depth_min, depth_max=depth_max,
        rate_min=rate_min, rate_max=rate_max, status=status, sort=sort, offset=offset, limit=limit,
    )
    return {"items": items, "total": total, "offset": offset, "limit": limit}


@router.get("/{design_id}", operation_id="get_design", response_model=DesignDetail, responses=_errors,
            summary="A design: graph, θ, metrics, candidate record, topology evaluations")
def get_design(design_id: DesignId, session: SessionDep) -> dict:
    return repo.design_detail(session, get_or_404(session, DesignRow, design_id))


MESH_TYPES = {"stl": "model/stl", "glb": "model/gltf-binary"}


@router.get(
    "/{design_id}/mesh",
    operation_id="get_mesh",
    response_class=Response,
    responses={200: {"content": {t: {} for t in MESH_TYPES.values()}, "description": "the mesh"},
               **_errors},
    summary="The hull mesh the hydrodynamics integrates over (STL or GLB)",
)
def get_mesh(
    design_id: DesignId,
    session: SessionDep,
    format: Annotated[Literal["stl", "glb"], Query(description="stl or glb")] = "stl",
) -> Response:
    d = get_or_404(session, DesignRow, design_id)
    data = d.mesh_stl if format == "stl" else d.mesh_glb
    if data is None:
        raise NotFoundError(f"{format} mesh of design", design_id)
    return Response(content=data, media_type=MESH_TYPES[format], headers={
        "Content-Disposition": f'attachment; filename="design-{design_id}.{format}"'})


@router.get(
    "/{design_id}/image",
    operation_id="get_image",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}, "description": "a PNG picture"}, **_errors},
    summary="A picture of the design (PNG)",
)
def get_image(design_id: DesignId, session: SessionDep) -> Response:
    d = get_or_404(session, DesignRow, design_id)
    if d.image_png is None:
        raise NotFoundError("image of design", design_id)
    return Response(content=d.image_png, media_type="image/png")
